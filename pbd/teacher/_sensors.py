"""The sensor environment of thesis §4.1.1, simulated: rates, noise, tremor and vision dropouts.

* Magnetic wrist tracker, 100 Hz: 0.18 mm RMS position and 0.5° RMS orientation error (§4.1.1,
  the Flock of Birds static accuracy); we draw isotropic Gaussian errors whose 3-D RMS equals
  those values.
* Physiological tremor of the hands (8-12 Hz, amplitude about 0.1 mm, plus a few hundredths of
  a degree): three sinusoids per axis with random frequencies and phases; it is present in
  pauses too, like a real hand's.
* Data glove, ~90 Hz: 20 joint angles with 0.3° noise (CyberGlove resolution < 1°).
* Tactile sensors, 100 Hz: one force per fingertip; noise of 0.02 N only while in contact,
  exactly zero otherwise (the elastomer reads nothing without pressure).
* Stereo vision, 15 Hz: object poses with 1 mm / 0.5° noise; an object is not detected while a
  hand is between the camera and the object (the palm centre within 3.5 cm of the line of
  sight and 4 cm nearer) with probability 0.6 per frame (the thesis uses two camera heads, so an
  occlusion is rarely complete), with probability 0.3 per frame while it is held, and 2 % random
  single-frame misses.

Every stream has its own random start offset (0-10 ms), so streams are asynchronous.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial.transform import Rotation

TRACKER_RATE = 100.0
GLOVE_RATE = 90.0
TACTILE_RATE = 100.0
VISION_RATE = 15.0
#: 3-D RMS of the tracker position error, m (§4.1.1).
TRACKER_POS_RMS = 0.18e-3
#: 3-D RMS of the tracker orientation error, rad (§4.1.1).
TRACKER_ROT_RMS = np.deg2rad(0.5)
GLOVE_SIGMA = np.deg2rad(0.3)
FORCE_SIGMA = 0.02
VISION_POS_SIGMA = 1e-3
VISION_ROT_SIGMA = np.deg2rad(0.5)
TREMOR_AMPLITUDE = 1e-4
TREMOR_ROT_AMPLITUDE = np.deg2rad(0.03)
TREMOR_BAND = (8.0, 12.0)
#: Camera of the stereo system (the robot head), world, m.
CAMERA_POSITION = np.array([0.1, 0.0, 1.55])
OCCLUSION_RADIUS = 0.035
#: The palm must be this much nearer to the camera than the object to hide it, m.
OCCLUSION_DEPTH = 0.04
#: Per-frame miss probability of an occluded object (two camera heads see past a hand often).
OCCLUDED_DROPOUT = 0.6
HELD_DROPOUT = 0.3
RANDOM_DROPOUT = 0.02

#: Sensor specification written into the ``pbd.demo`` metadata.
SENSOR_SPECS = {
    "tracker": {
        "rate_hz": TRACKER_RATE,
        "position_rms_m": TRACKER_POS_RMS,
        "orientation_rms_rad": float(TRACKER_ROT_RMS),
    },
    "glove": {"rate_hz": GLOVE_RATE, "sigma_rad": float(GLOVE_SIGMA), "joints": 20},
    "tactile": {"rate_hz": TACTILE_RATE, "sigma_n": FORCE_SIGMA},
    "vision": {
        "rate_hz": VISION_RATE,
        "position_sigma_m": VISION_POS_SIGMA,
        "orientation_sigma_rad": float(VISION_ROT_SIGMA),
        "camera": CAMERA_POSITION.tolist(),
    },
    "tremor": {"band_hz": list(TREMOR_BAND), "amplitude_m": TREMOR_AMPLITUDE},
}


def sample_times(duration: float, rate: float, rng: np.random.Generator) -> NDArray[np.float64]:
    """Sample times ``(n,)`` at ``rate`` Hz over ``[0, duration]`` with a random start offset."""
    t0 = rng.uniform(0.0, 0.01)
    return t0 + np.arange(0.0, duration - t0, 1.0 / rate)


@dataclass(frozen=True)
class Tremor:
    """Physiological tremor of one hand: sums of sinusoids (3 per axis).

    Attributes
    ----------
    freqs, phases, amps : ndarray, shape (6, 3)
        Per axis (x, y, z, rx, ry, rz) and component: Hz, rad, m or rad.
    """

    freqs: NDArray[np.float64]
    phases: NDArray[np.float64]
    amps: NDArray[np.float64]

    @classmethod
    def sample(cls, rng: np.random.Generator) -> Tremor:
        """A random tremor in the 8-12 Hz band."""
        freqs = rng.uniform(*TREMOR_BAND, (6, 3))
        phases = rng.uniform(0.0, 2 * np.pi, (6, 3))
        scale = np.array([TREMOR_AMPLITUDE] * 3 + [TREMOR_ROT_AMPLITUDE] * 3)[:, None]
        amps = scale * rng.uniform(0.5, 1.0, (6, 3)) / np.sqrt(3.0)
        return cls(freqs, phases, amps)

    def __call__(self, t: NDArray[np.float64]) -> NDArray[np.float64]:
        """Tremor offsets ``(n, 6)``: position (m) and rotation vector (rad)."""
        arg = 2 * np.pi * t[:, None, None] * self.freqs[None] + self.phases[None]
        return np.sum(self.amps[None] * np.sin(arg), axis=2)


def perturb_poses(
    T: NDArray[np.float64],
    dx: NDArray[np.float64],
    drot: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions ``(n, 3)`` and quaternions ``(n, 4)`` of ``T`` (n, 4, 4) moved by world offsets.

    ``dx`` (n, 3) is added to the position, ``drot`` (n, 3) rotation vectors pre-multiply.
    """
    p = T[:, :3, 3] + dx
    R = Rotation.from_rotvec(drot) * Rotation.from_matrix(T[:, :3, :3])
    return p, R.as_quat(canonical=True)


def tracker_noise(
    n: int, rng: np.random.Generator
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Position ``(n, 3)`` and rotation ``(n, 3)`` errors with the tracker's 3-D RMS."""
    return (
        rng.normal(0.0, TRACKER_POS_RMS / np.sqrt(3.0), (n, 3)),
        rng.normal(0.0, TRACKER_ROT_RMS / np.sqrt(3.0), (n, 3)),
    )


def occluded(palms: list[NDArray[np.float64]], objects: NDArray[np.float64]) -> NDArray[np.bool_]:
    """Whether a palm centre hides an object from the camera.

    Parameters
    ----------
    palms : list of ndarray, shape (n, 3)
        Palm centres of the hands at the vision times.
    objects : ndarray, shape (n, 3)
        Object positions at the same times.

    Returns
    -------
    ndarray of bool, shape (n,)
    """
    ray = objects - CAMERA_POSITION
    length = np.linalg.norm(ray, axis=1)
    u = ray / np.maximum(length, 1e-9)[:, None]
    hidden = np.zeros(objects.shape[0], dtype=bool)
    for palm in palms:
        v = palm - CAMERA_POSITION
        along = np.sum(v * u, axis=1)
        perp = np.linalg.norm(v - along[:, None] * u, axis=1)
        hidden |= (along > 0) & (along < length - OCCLUSION_DEPTH) & (perp < OCCLUSION_RADIUS)
    return hidden
