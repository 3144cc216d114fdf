# Stage report (DESIGN.md §5): segmentation + preliminary model -> results/<task>/report.md
# with pictures (segmentation plot, learned regions in the scene) and the plan of the model in a
# fresh scene sample (result, checks, key frames).


rule report:
    input:
        demos=lambda wc: ingested_demos(wc.task, "initial"),
        segmentation=rules.segment.output,
        model=rules.deduce.output.model,
        summary=rules.deduce.output.summary,
        plan=rules.plan.output.summary,
        frames=rules.plan_frames.output,
    output:
        "results/{task}/report.md",
    log:
        "results/{task}/logs/report.log",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.report {input.demos} --task {wildcards.task} "
        "--segmentation {input.segmentation} --model {input.model} "
        "--summary {input.summary} --plan-summary {input.plan} --plan-frames {input.frames} "
        "--out {output} > {log} 2>&1"
