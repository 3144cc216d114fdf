"""Grasp classification from data-glove joint angles (thesis §4.1.2).

The thesis labels every time step of a demonstration with the grasp class of each hand, using a
support vector machine trained on many demonstrated grasps of the Cutkosky grasp hierarchy
(Cutkosky 1989). We have no recorded grasp corpus, so the training set is synthesized
(:func:`synthesize_postures`): for each class a prototype 20-DOF posture (glove order, rad; see
:data:`GRASP_PROTOTYPES`) is varied the way different users and objects vary it:

* per-sample, per-joint user / hand-size variability, normal with ``user_sigma`` (default 6°;
  the brief's 5–10°),
* a common flexion scale ``1 + s``, ``s ~ U(-scale, scale)`` (default 10 %), because the same
  grasp closes further around a thinner object,
* glove sensor noise, normal with ``glove_sigma`` (default 1.5°),

clipped to the human joint limits of :class:`pbd.world.HumanHand`.

The classifier (:class:`GraspClassifier`) is an RBF-kernel ``sklearn.svm.SVC`` on standardized
angles inside a ``Pipeline``. Persistence uses no pickle: :meth:`GraspClassifier.save` writes the
training set (float64 angles, unicode labels) and the hyperparameters to an ``.npz`` (read back
with ``allow_pickle=False``) plus a JSON sidecar (classes, parameters, sha256 of the ``.npz``,
scikit-learn version); :meth:`GraspClassifier.load` refits. That is safe because both steps are
deterministic: ``StandardScaler`` is closed form and libsvm's SMO solver on the same data, the same
hyperparameters and the same sample order converges to the same support vectors, and the optional
Platt scaling uses unshuffled stratified folds. A refit on the default 11 classes x 200 postures
takes well under a second (about 0.05 s here).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import sklearn
from numpy.typing import ArrayLike, NDArray
from sklearn.base import BaseEstimator, ClassifierMixin
from sklearn.calibration import CalibratedClassifierCV
from sklearn.pipeline import Pipeline
from sklearn.preprocessing import StandardScaler
from sklearn.svm import SVC

from pbd._atomic import write_text_atomic
from pbd._errors import PbdError
from pbd.world import POSTURES, HumanHand

__all__ = [
    "GRASP_PROTOTYPES",
    "NON_GRASP_CLASSES",
    "GraspClassifier",
    "synthesize_postures",
]

_FORMAT = "pbd.grasp_classifier/1"


def _posture(thumb, index, middle, ring, little) -> NDArray[np.float64]:
    a = np.array([*thumb, *index, *middle, *ring, *little], dtype=np.float64)
    a.setflags(write=False)
    return a


#: Prototype posture (20 angles in glove order, rad) of each grasp class. The hand model's named
#: postures (``pbd.world.POSTURES``) plus two Cutkosky classes it lacks: ``power_disc`` (fingers
#: spread around a lid, curled mainly at the MCP joints, thumb opposed) and ``precision_disc``
#: (finger pads on a small disc, fingers spread and nearly straight). ``open`` and ``relaxed``
#: are the no-grasp states of a free hand.
GRASP_PROTOTYPES: Mapping[str, NDArray[np.float64]] = MappingProxyType(
    {
        **{k: v for k, v in POSTURES.items()},
        "power_disc": _posture(
            [1.0, 0.35, 0.15, 0.15],
            [0.3, 1.1, 0.45, 0.15],
            [0.05, 1.1, 0.5, 0.15],
            [-0.2, 1.1, 0.5, 0.15],
            [-0.35, 1.05, 0.45, 0.15],
        ),
        "precision_disc": _posture(
            [0.95, 0.6, 0.1, 0.1],
            [0.3, 0.45, 0.15, 0.05],
            [0.05, 0.45, 0.15, 0.05],
            [-0.2, 0.45, 0.15, 0.05],
            [-0.35, 0.45, 0.15, 0.05],
        ),
    }
)

#: Classes that mean "no object held" (label hands that are free).
NON_GRASP_CLASSES: tuple[str, ...] = ("open", "relaxed", "pointing")


def synthesize_postures(
    n_per_class: int,
    rng: np.random.Generator | int | None = None,
    *,
    classes: Sequence[str] | None = None,
    user_sigma: float = float(np.deg2rad(6.0)),
    glove_sigma: float = float(np.deg2rad(1.5)),
    scale: float = 0.1,
) -> tuple[NDArray[np.float64], NDArray[np.str_]]:
    """Synthetic glove postures around each class prototype (see the module docstring).

    Parameters
    ----------
    n_per_class : int
        Postures per class.
    rng : numpy.random.Generator or int, optional
        Random source or seed.
    classes : sequence of str, optional
        Keys of :data:`GRASP_PROTOTYPES` (default all, in its order).
    user_sigma : float
        Per-joint user/hand-size variability (standard deviation), rad.
    glove_sigma : float
        Glove sensor noise (standard deviation), rad.
    scale : float
        Half width of the uniform common flexion scale factor around 1.

    Returns
    -------
    X : ndarray, shape (n_per_class * k, 20)
        Joint angles, rad, glove order.
    y : ndarray of str, shape (n_per_class * k,)
        Class labels, grouped by class.
    """
    if n_per_class < 1:
        raise ValueError(f"n_per_class must be >= 1, got {n_per_class}")
    rng = np.random.default_rng(rng)
    names = list(GRASP_PROTOTYPES) if classes is None else list(classes)
    unknown = [c for c in names if c not in GRASP_PROTOTYPES]
    if unknown:
        raise ValueError(f"unknown grasp classes {unknown}; known: {list(GRASP_PROTOTYPES)}")
    hand = HumanHand("right")
    proto = np.stack([GRASP_PROTOTYPES[c] for c in names])  # (k, 20)
    k = len(names)
    base = np.repeat(proto, n_per_class, axis=0)
    s = 1.0 + rng.uniform(-scale, scale, size=(k * n_per_class, 1))
    X = base * s + rng.normal(0.0, user_sigma, size=base.shape)
    X = hand.clip(X) + rng.normal(0.0, glove_sigma, size=base.shape)
    y = np.repeat(np.array(names, dtype=np.str_), n_per_class)
    return X, y


def _check_X(X: ArrayLike) -> NDArray[np.float64]:
    a = np.asarray(X, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] != 20:
        raise ValueError(f"glove postures must have shape (n, 20), got {a.shape}")
    return a


class GraspClassifier(ClassifierMixin, BaseEstimator):
    """RBF support vector machine on standardized glove angles (thesis §4.1.2).

    Parameters
    ----------
    C : float
        SVM regularization.
    gamma : float or {"scale", "auto"}
        RBF width (on standardized angles).
    probability : bool
        Also fit Platt scaling (``CalibratedClassifierCV``, 5 folds) so that
        :meth:`predict_proba` is available (about 5x slower fit).
    random_state : int, optional
        Passed to ``SVC`` (scikit-learn convention; the RBF SVM fit itself is deterministic).

    Attributes
    ----------
    classes_ : ndarray of str
    pipeline_ : sklearn.pipeline.Pipeline
        ``StandardScaler`` then ``SVC``.
    X_train_ : ndarray, shape (n, 20)
    y_train_ : ndarray of str, shape (n,)
        The training set (kept so the model can be saved without pickle).
    """

    def __init__(
        self,
        C: float = 10.0,
        gamma: float | str = "scale",
        probability: bool = False,
        random_state: int | None = None,
    ) -> None:
        self.C = C
        self.gamma = gamma
        self.probability = probability
        self.random_state = random_state

    def fit(self, X: ArrayLike, y: ArrayLike) -> GraspClassifier:
        """Fit on postures ``X`` (n, 20) rad with labels ``y`` (n,); returns self."""
        Xa = _check_X(X)
        ya = np.asarray(y).astype(np.str_)
        if ya.shape != (Xa.shape[0],):
            raise ValueError(f"y must have shape ({Xa.shape[0]},), got {ya.shape}")
        svc: Any = SVC(C=self.C, kernel="rbf", gamma=self.gamma, random_state=self.random_state)
        if self.probability:
            # Platt scaling on unshuffled stratified folds: deterministic, so a refit after
            # load reproduces the probabilities (SVC(probability=True) is deprecated).
            svc = CalibratedClassifierCV(svc, method="sigmoid", ensemble=False)
        pipe = Pipeline([("scale", StandardScaler()), ("svc", svc)])
        pipe.fit(Xa, ya)
        self.pipeline_ = pipe
        self.classes_ = pipe.classes_
        self.X_train_ = Xa.copy()
        self.y_train_ = ya.copy()
        return self

    def predict(self, X: ArrayLike) -> NDArray[np.str_]:
        """Grasp class of each posture ``X`` (n, 20) rad -> (n,) labels."""
        return self.pipeline_.predict(_check_X(X))

    def decision_function(self, X: ArrayLike) -> NDArray[np.float64]:
        """One-vs-rest SVM decision values, shape (n, n_classes)."""
        svc = self.pipeline_[-1]
        if isinstance(svc, CalibratedClassifierCV):
            svc = svc.calibrated_classifiers_[0].estimator
        return svc.decision_function(self.pipeline_[0].transform(_check_X(X)))

    def predict_proba(self, X: ArrayLike) -> NDArray[np.float64]:
        """Class probabilities (n, n_classes); needs ``probability=True``."""
        if not self.probability:
            raise AttributeError("predict_proba needs GraspClassifier(probability=True)")
        return self.pipeline_.predict_proba(_check_X(X))

    # ------------------------------------------------------------------ persistence

    def save(self, path: str | os.PathLike[str], extra: Mapping[str, Any] | None = None) -> Path:
        """Write ``path`` (``.npz``: training set + hyperparameters) and ``path`` ``.json``.

        Both files are written atomically. ``extra`` is stored in the JSON sidecar (e.g. how the
        training set was synthesized).
        """
        path = Path(path)
        if not hasattr(self, "pipeline_"):
            raise ValueError("GraspClassifier is not fitted")
        gamma = self.gamma if isinstance(self.gamma, str) else float(self.gamma)
        params = {
            "C": float(self.C),
            "gamma": gamma,
            "probability": bool(self.probability),
            "random_state": self.random_state,
        }
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp.npz", dir=path.parent)
        os.close(fd)
        try:
            np.savez_compressed(
                tmp,
                X=self.X_train_,
                y=self.y_train_,
                params=np.array(json.dumps(params, sort_keys=True)),
                format=np.array(_FORMAT),
            )
            digest = hashlib.sha256(Path(tmp).read_bytes()).hexdigest()
            os.chmod(tmp, 0o644)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        side = {
            "format": _FORMAT,
            "model": path.name,
            "sha256": digest,
            "params": params,
            "classes": self.classes_.tolist(),
            "n_train": int(self.X_train_.shape[0]),
            "sklearn": sklearn.__version__,
            **dict(extra or {}),
        }
        write_text_atomic(_sidecar(path), json.dumps(side, indent=2, sort_keys=True) + "\n")
        return path

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> GraspClassifier:
        """Read a model written by :meth:`save` (``allow_pickle=False``) and refit it.

        Raises
        ------
        PbdError
            Missing, unreadable or foreign file (naming it).
        """
        p = Path(path)
        try:
            with np.load(p, allow_pickle=False) as z:
                fmt = str(z["format"])
                X, y, params = z["X"], z["y"], json.loads(str(z["params"]))
        except FileNotFoundError as exc:
            raise PbdError("grasp classifier model not found", file=str(p)) from exc
        except (OSError, KeyError, ValueError) as exc:
            raise PbdError(f"not a grasp classifier model ({exc})", file=str(p)) from exc
        if fmt != _FORMAT:
            raise PbdError(f"format {fmt!r}, expected {_FORMAT!r}", file=str(p))
        side = _sidecar(p)
        if side.exists():
            meta = json.loads(side.read_text())
            digest = hashlib.sha256(p.read_bytes()).hexdigest()
            if meta.get("sha256") != digest:
                raise PbdError(
                    f"model does not match its sidecar {side.name} (sha256 differs)", file=str(p)
                )
        return cls(**params).fit(X, y)


def _sidecar(path: Path) -> Path:
    return path.with_suffix(".json")
