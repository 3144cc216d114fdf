# Stage contact_frames (DESIGN.md §5; thesis §4.2.2): contact frames of the accepted initial
# demonstrations -> results/<task>/contact_frames/contact_frames.yaml.
# demo_ids() comes from workflows/common.smk.


rule contact_frames:
    input:
        demos=lambda wildcards: [
            f"results/{wildcards.task}/ingest/initial/{d}.mcap"
            for d in demo_ids(wildcards.task, "initial")
        ],
        segmentation="results/{task}/segment/segmentation.yaml",
    output:
        "results/{task}/contact_frames/contact_frames.yaml",
    log:
        "results/{task}/logs/contact_frames.log",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.contact_frames {input.demos} --segmentation {input.segmentation} "
        "--out {output} > {log} 2>&1"
