# Stage synthesize (DESIGN.md §5): the synthetic teacher writes raw_demos/<task>/<set>/<demo>.mcap.
# One job per demonstration (demo i is seeded with [seed, i], so a single file equals the one a
# whole-set run writes); raw_demos() in common.smk gives the explicit file list of a set. The
# set's scene file is an input too: editing a scene re-records its demonstrations.
rule synthesize:
    input:
        task="workflows/tasks/{task}.yaml",
        scene=lambda wc: f"workflows/scenes/{demo_scene(wc.task, wc.set)}.yaml",
    output:
        "raw_demos/{task}/{set}/{demo}.mcap",
    log:
        "results/{task}/logs/synthesize/{set}/{demo}.log",
    wildcard_constraints:
        set="initial|second",
        demo=r"demo_\d{3}",
    conda:
        "envs/pbd.yaml"
    params:
        out=lambda wc: f"raw_demos/{wc.task}/{wc.set}",
    shell:
        "python -m stages.synthesize {input.task} --set {wildcards.set} --out {params.out} "
        "--demo {wildcards.demo} > {log} 2>&1"
