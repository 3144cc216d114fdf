# Stage plan (DESIGN.md §4.5, §6; thesis §3.4, §5.2): the preliminary model of a task planned
# for the task's robot in a fresh sample of the initial demonstrations' scene distribution
# -> results/<task>/plan/plan.mcap
# and summary.yaml (success, progress, reason, planning time, per-constraint statistics,
# path re-check, physics replay, deferred constraints). The stage exits 1 when planning fails;
# the rule keeps that result (the report shows it) and fails only without a summary.
# rule plan_frames renders key frames of the plan with `pbd render-plan`.
# task_file(), task_attr() and demo_scene() come from workflows/common.smk, rules.deduce from workflows/deduce.smk.


rule plan:
    input:
        model=rules.deduce.output.model,
        task=lambda wc: task_file(wc.task),
    output:
        mcap="results/{task}/plan/plan.mcap",
        summary="results/{task}/plan/summary.yaml",
    log:
        "results/{task}/logs/plan.log",
    conda:
        "envs/pbd.yaml"
    params:
        scene=lambda wc: demo_scene(wc.task, "initial"),
        robot=lambda wc: task_attr(wc.task, "robot"),
        seed=config.get("plan_seed", 0),
        time_limit=config.get("plan_time_limit", 30),
    # A planning failure is a result (written to the summary and shown in the report); only
    # a stage that could not write its summary fails the job.
    shell:
        "python -m stages.plan {input.model} --scene {params.scene} --robot {params.robot} "
        "--seed {params.seed} --time-limit {params.time_limit} --out {output.mcap} "
        "--summary {output.summary} > {log} 2>&1 "
        "|| grep -q '^success: false' {output.summary}"


rule plan_frames:
    input:
        rules.plan.output.mcap,
    output:
        directory("results/{task}/plan/frames"),
    log:
        "results/{task}/logs/plan_frames.log",
    conda:
        "envs/pbd.yaml"
    shell:
        "pbd render-plan {input} --out {output} --regions > {log} 2>&1"
