"""Stage ``train_grasp_classifier``: the SVM grasp classifier that ingest applies (thesis §4.1.2).

Synthesizes ``n_per_class`` training postures per grasp class and, independently, as many held-out
postures (both with user variability and glove noise, :func:`pbd.learning.synthesize_postures`),
fits :class:`pbd.learning.GraspClassifier`, and writes

* ``out_path`` (``results/grasp_classifier/model.npz``) and its JSON sidecar ``model.json``,
* ``report.md`` (held-out accuracy, per-class recall) and ``confusion.csv`` (rows: true class,
  columns: predicted class, counts) next to it.

``python -m stages.train_grasp_classifier --out results/grasp_classifier/model.npz``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from sklearn.metrics import confusion_matrix

from pbd._atomic import write_text_atomic
from pbd._errors import PbdError
from pbd.learning import GraspClassifier, synthesize_postures

DEFAULT_OUT = Path("results/grasp_classifier/model.npz")


def run(
    out_path: str | os.PathLike[str] = DEFAULT_OUT,
    n_per_class: int = 200,
    seed: int = 0,
    *,
    C: float = 10.0,
    gamma: float | str = "scale",
) -> dict[str, Any]:
    """Train, evaluate on held-out synthetic postures and save the grasp classifier.

    Parameters
    ----------
    out_path : str or Path
        Model file (``.npz``); the sidecar, report and confusion matrix go beside it.
    n_per_class : int
        Training postures per class (and held-out postures per class).
    seed : int
        Seeds the training and the held-out sets (independent streams).

    Returns
    -------
    dict
        ``accuracy`` (held-out), ``classes``, ``per_class_recall``, ``n_train``, ``n_test``,
        ``fit_seconds``, and the paths written (``model``, ``report``, ``confusion``).
    """
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    train_rng, test_rng = np.random.default_rng(seed).spawn(2)
    X, y = synthesize_postures(n_per_class, train_rng)
    Xt, yt = synthesize_postures(n_per_class, test_rng)
    t0 = time.perf_counter()
    clf = GraspClassifier(C=C, gamma=gamma, random_state=seed).fit(X, y)
    fit_s = time.perf_counter() - t0
    pred = clf.predict(Xt)
    labels = clf.classes_.tolist()
    cm = confusion_matrix(yt, pred, labels=labels)
    acc = float(np.mean(pred == yt))
    recall = {c: float(cm[i, i] / max(cm[i].sum(), 1)) for i, c in enumerate(labels)}
    synth = {
        "n_per_class": n_per_class,
        "seed": seed,
        "user_sigma_deg": 6.0,
        "glove_sigma_deg": 1.5,
    }
    clf.save(out, extra={"synthesis": synth, "heldout_accuracy": acc})
    conf_path = out.parent / "confusion.csv"
    write_text_atomic(conf_path, pd.DataFrame(cm, index=labels, columns=labels).to_csv())
    rows = "\n".join(f"| {c} | {recall[c] * 100:.1f} |" for c in labels)
    report = (
        "# Grasp classifier (thesis §4.1.2)\n\n"
        f"RBF SVM (C={C}, gamma={gamma}) on standardized glove angles, {len(labels)} classes, "
        f"{X.shape[0]} synthetic training postures ({n_per_class} per class, seed {seed}): "
        "per-joint user variability 6°, flexion scale ±10 %, glove noise 1.5°.\n\n"
        f"**Held-out accuracy: {acc * 100:.2f} %** on {Xt.shape[0]} independent postures "
        f"(fit {fit_s:.2f} s).\n\n"
        f"| class | recall % |\n|---|---|\n{rows}\n\n"
        f"Confusion matrix (rows true, columns predicted): `{conf_path.name}`.\n"
    )
    report_path = out.parent / "report.md"
    write_text_atomic(report_path, report)
    return {
        "accuracy": acc,
        "classes": labels,
        "per_class_recall": recall,
        "n_train": int(X.shape[0]),
        "n_test": int(Xt.shape[0]),
        "fit_seconds": fit_s,
        "model": str(out),
        "report": str(report_path),
        "confusion": str(conf_path),
    }


def main(argv: list[str] | None = None) -> int:
    """Command line: ``python -m stages.train_grasp_classifier [--out M] [--n N] [--seed S]``."""
    ap = argparse.ArgumentParser(prog="python -m stages.train_grasp_classifier")
    ap.add_argument("--out", default=str(DEFAULT_OUT), help="model .npz to write")
    ap.add_argument("--n-per-class", type=int, default=200, help="postures per class")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    try:
        rep = run(args.out, args.n_per_class, args.seed)
    except PbdError as exc:
        print(f"train_grasp_classifier: {exc}", file=sys.stderr)
        return 1
    print(f"grasp classifier: held-out accuracy {rep['accuracy'] * 100:.2f} % -> {rep['model']}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
