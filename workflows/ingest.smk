# Stage ingest (DESIGN.md §4.2, §5; thesis §4.1.2): a raw demonstration MCAP -> the derived MCAP
# (one clock, fingertip FK, contact pairs Δx < 5 mm, grasp class per hand, velocities).
# train_grasp_classifier fits the SVM grasp classifier once; every ingest job applies it.


rule train_grasp_classifier:
    output:
        model="results/grasp_classifier/model.npz",
        sidecar="results/grasp_classifier/model.json",
        report="results/grasp_classifier/report.md",
        confusion="results/grasp_classifier/confusion.csv",
    log:
        "results/grasp_classifier/train.log",
    conda:
        "envs/pbd.yaml"
    params:
        n_per_class=config.get("grasp_classifier", {}).get("n_per_class", 200),
        seed=config.get("grasp_classifier", {}).get("seed", 0),
    shell:
        "python -m stages.train_grasp_classifier --out {output.model} "
        "--n-per-class {params.n_per_class} --seed {params.seed} > {log} 2>&1"


rule ingest:
    input:
        raw="raw_demos/{task}/{set}/{demo}.mcap",
        task="workflows/tasks/{task}.yaml",
        classifier="results/grasp_classifier/model.npz",
    output:
        "results/{task}/ingest/{set}/{demo}.mcap",
    log:
        "results/{task}/logs/ingest/{set}/{demo}.log",
    wildcard_constraints:
        set="initial|second|tests",
    conda:
        "envs/pbd.yaml"
    shell:
        "python -m stages.ingest {input.raw} --task {input.task} "
        "--classifier {input.classifier} --out {output} > {log} 2>&1"
