# Stage deduce (DESIGN.md §5; thesis §4.2.1, §4.2.3-4.2.4): the accepted initial demonstrations,
# their segmentation and contact frames -> the preliminary strategy graph
# models/<task>/preliminary.yaml (constraint set 1 or 2 from the task file).
# The stage refuses to overwrite a model it did not write (hand edits survive re-runs). The
# summary has the constraint counts beside the thesis's and the training re-check (0 violations).
# ingested_demos() and task_file() come from workflows/common.smk.


rule deduce:
    input:
        demos=lambda wc: ingested_demos(wc.task, "initial"),
        segmentation=rules.segment.output,
        contact_frames=rules.contact_frames.output,
        task=lambda wc: task_file(wc.task),
    output:
        model="models/{task}/preliminary.yaml",
        summary="results/{task}/deduce/summary.yaml",
    log:
        "results/{task}/logs/deduce.log",
    conda:
        "envs/pbd.yaml"
    threads: 2
    shell:
        "python -m stages.deduce {input.demos} --segmentation {input.segmentation} "
        "--contact-frames {input.contact_frames} --task {input.task} --out {output.model} "
        "--summary {output.summary} --jobs {threads} --no-progress > {log} 2>&1"
