# Stage contact_frames (DESIGN.md §5; thesis §4.2.2): contact frames of the accepted initial
# demonstrations -> results/<task>/contact_frames/contact_frames.yaml.
# demo_ids() comes from workflows/common.smk.


rule contact_frames:
    input:
        demos=lambda wc: ingested_demos(wc.task, "initial"),
        segmentation=rules.segment.output,
    output:
        "results/{task}/contact_frames/contact_frames.yaml",
    log:
        "results/{task}/logs/contact_frames.log",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.contact_frames {input.demos} --segmentation {input.segmentation} "
        "--out {output} > {log} 2>&1"
