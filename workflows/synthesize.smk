# Stage synthesize (DESIGN.md §5): the synthetic teacher writes raw_demos/<task>/<set>/<demo>.mcap.
# One job per demonstration (demo i is seeded with [seed, i], so a single file equals the one a
# whole-set run writes); synthesize_outputs() gives downstream rules the explicit file list of a
# set, computed from the task file through pbd.tasks.
from pbd.tasks import load_task as _pbd_load_task, task_path as _pbd_task_path


def synthesize_outputs(task, set_name):
    """The recordings of one demonstration set: raw_demos/<task>/<set>/demo_000.mcap ..."""
    t = _pbd_load_task(_pbd_task_path(task))
    return [f"raw_demos/{task}/{set_name}/{d}.mcap" for d in t.demo_ids(set_name)]


rule synthesize:
    input:
        task="workflows/tasks/{task}.yaml",
    output:
        "raw_demos/{task}/{set}/{demo}.mcap",
    params:
        out=lambda wc: f"raw_demos/{wc.task}/{wc.set}",
    log:
        "results/{task}/logs/synthesize/{set}/{demo}.log",
    wildcard_constraints:
        set="initial|second",
        demo=r"demo_\d{3}",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.synthesize {input.task} --set {wildcards.set} --out {params.out} "
        "--demo {wildcards.demo} > {log} 2>&1"
