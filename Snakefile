# pbd pipeline: demonstrations -> strategy graphs -> plans (DESIGN.md §5).
# Thin on purpose: stage rules live in workflows/<stage>.smk, their logic in stages/<stage>.py.


configfile: "workflows/config.yaml"


include: "workflows/common.smk"
include: "workflows/synthesize.smk"
include: "workflows/ingest.smk"
include: "workflows/segment.smk"
include: "workflows/contact_frames.smk"
include: "workflows/deduce.smk"
include: "workflows/plan.smk"
include: "workflows/report.smk"


rule all:
    input:
        expand("results/{task}/report.md", task=config["task"]),
