"""The SVM grasp classifier (thesis §4.1.2): accuracy, persistence without pickle, stage."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pandas as pd
import pytest

from pbd._errors import PbdError
from pbd.learning import GRASP_PROTOTYPES, GraspClassifier, synthesize_postures
from pbd.world import HumanHand
from stages.train_grasp_classifier import run


@pytest.fixture(scope="module")
def fitted():
    X, y = synthesize_postures(120, np.random.default_rng(3))
    return GraspClassifier(random_state=0).fit(X, y)


def test_synthesized_postures_shape_labels_and_limits():
    X, y = synthesize_postures(50, 1, user_sigma=0.0, glove_sigma=0.0, scale=0.0)
    assert X.shape == (50 * len(GRASP_PROTOTYPES), 20)
    assert list(dict.fromkeys(y.tolist())) == list(GRASP_PROTOTYPES)
    hand = HumanHand("right")
    # Without variability every sample is its (clipped) prototype.
    for c, proto in GRASP_PROTOTYPES.items():
        np.testing.assert_allclose(X[y == c], np.tile(hand.clip(proto), (50, 1)), atol=1e-12)
    X2, _ = synthesize_postures(50, 1)
    spread = np.std(X2[y == "hook"] - GRASP_PROTOTYPES["hook"], axis=0)
    assert 0.05 < float(np.median(spread)) < 0.25  # ~6-8 degrees of user variability + noise
    with pytest.raises(ValueError, match="unknown grasp classes"):
        synthesize_postures(3, 0, classes=["karate_chop"])


def test_heldout_accuracy_at_least_95_percent(fitted):
    Xt, yt = synthesize_postures(100, np.random.default_rng(99))
    acc = float(np.mean(fitted.predict(Xt) == yt))
    assert acc >= 0.95, acc
    assert set(fitted.classes_) == set(GRASP_PROTOTYPES)
    assert fitted.score(Xt, yt) == pytest.approx(acc)


def test_save_load_round_trip_identical_predictions_without_pickle(fitted, tmp_path):
    path = fitted.save(tmp_path / "m" / "model.npz", extra={"note": "test"})
    side = json.loads((tmp_path / "m" / "model.json").read_text())
    assert side["classes"] == fitted.classes_.tolist() and side["note"] == "test"
    with np.load(path, allow_pickle=False) as z:  # raises if anything needs pickle
        assert z["X"].dtype == np.float64 and z["y"].dtype.kind == "U"
    with zipfile.ZipFile(path) as zf:
        assert sorted(zf.namelist()) == ["X.npy", "format.npy", "params.npy", "y.npy"]
    loaded = GraspClassifier.load(path)
    Xq, _ = synthesize_postures(40, np.random.default_rng(5))
    assert np.array_equal(loaded.predict(Xq), fitted.predict(Xq))
    np.testing.assert_allclose(loaded.decision_function(Xq), fitted.decision_function(Xq), atol=0)
    assert loaded.get_params() == fitted.get_params()


def test_load_rejects_tampered_or_foreign_files(fitted, tmp_path):
    path = fitted.save(tmp_path / "model.npz")
    side = tmp_path / "model.json"
    meta = json.loads(side.read_text())
    meta["sha256"] = "0" * 64
    side.write_text(json.dumps(meta))
    with pytest.raises(PbdError, match="sha256 differs"):
        GraspClassifier.load(path)
    bad = tmp_path / "other.npz"
    np.savez(bad, a=np.zeros(3))
    with pytest.raises(PbdError, match="not a grasp classifier model"):
        GraspClassifier.load(bad)
    with pytest.raises(PbdError, match="not found"):
        GraspClassifier.load(tmp_path / "missing.npz")


def test_predict_proba_needs_probability_and_sums_to_one():
    X, y = synthesize_postures(30, 0, classes=["open", "fist", "hook"])
    with pytest.raises(AttributeError, match="probability=True"):
        GraspClassifier().fit(X, y).predict_proba(X)
    clf = GraspClassifier(probability=True).fit(X, y)
    P = clf.predict_proba(X[:10])
    np.testing.assert_allclose(P.sum(axis=1), 1.0, atol=1e-9)
    assert np.array_equal(clf.classes_[P.argmax(axis=1)], clf.predict(X[:10]))
    with pytest.raises(ValueError, match=r"shape \(n, 20\)"):
        clf.predict(np.zeros((2, 19)))


def test_train_stage_writes_model_report_and_confusion(tmp_path):
    rep = run(tmp_path / "gc" / "model.npz", n_per_class=60, seed=2)
    assert rep["accuracy"] >= 0.95
    cm = pd.read_csv(rep["confusion"], index_col=0)
    assert list(cm.index) == list(cm.columns) == rep["classes"]
    assert int(cm.to_numpy().sum()) == rep["n_test"] == 60 * len(GRASP_PROTOTYPES)
    assert np.trace(cm.to_numpy()) / rep["n_test"] == pytest.approx(rep["accuracy"])
    text = (tmp_path / "gc" / "report.md").read_text()
    assert f"{rep['accuracy'] * 100:.2f} %" in text
    again = run(tmp_path / "gc2" / "model.npz", n_per_class=60, seed=2)
    assert again["accuracy"] == rep["accuracy"]
