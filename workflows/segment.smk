# Stage segment (DESIGN.md §5; thesis §4.1.3, §4.2.1): pauses of every initial demonstration,
# reference and rejected demos -> results/<task>/segment/segmentation.yaml. Parameters come
# from the task file's `segment:` key.
# demo_ids() comes from workflows/common.smk; the first demo is the reference.


rule segment:
    input:
        demos=lambda wc: ingested_demos(wc.task, "initial"),
        task=lambda wc: task_file(wc.task),
    output:
        "results/{task}/segment/segmentation.yaml",
    log:
        "results/{task}/logs/segment.log",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.segment {input.demos} --task {input.task} --out {output} "
        "> {log} 2>&1"
