"""Pieces of the deduction: motion detection under tracker noise, screened region fits."""

from __future__ import annotations

import numpy as np
import pytest

from pbd.learning._deduce import REFINE_RATIO, _fit_region
from pbd.learning._deduce_state import pose_change, smoothing_width
from pbd.regions import fit_best
from pbd.regions import from_dict as region_from_dict
from pbd.spatial import matrix_from_rotvec


def _track(rng, n, motion=(0.0, 0.0, 0.0), turn=0.0, pos_sigma=0.0015, rot_deg=0.5):
    """A pose track at 100 Hz with vision-like noise held at 15 Hz (§4.1.1)."""
    s = np.linspace(0.0, 1.0, n)
    motion, rot_sigma = np.asarray(motion, dtype=float), np.deg2rad(rot_deg)
    T = np.tile(np.eye(4), (n, 1, 1))
    held = np.repeat(np.arange(0, n, 7), 7)[:n]  # sample-and-hold of a 15 Hz camera
    dp = rng.normal(0, pos_sigma, (n, 3))[held]
    dr = rng.normal(0, rot_sigma, (n, 3))[held]
    T[:, :3, 3] = s[:, None] * motion + dp
    T[:, :3, :3] = matrix_from_rotvec(dr + np.outer(s, [0.0, 0.0, turn]))
    return T


def test_still_object_under_vision_noise_does_not_move():
    rng = np.random.default_rng(0)
    times = np.arange(2000) * 0.01
    w = smoothing_width(times)
    assert w == 50
    dp, dr = pose_change(_track(rng, 2000), w)
    assert dp < 0.005 and dr < 0.06
    # The raw maximum would have called it moving.
    raw_dp, _ = pose_change(_track(np.random.default_rng(0), 2000), 1)
    assert raw_dp > dp


@pytest.mark.parametrize(("motion", "turn"), [((0.02, 0.0, 0.0), 0.0), ((0.0, 0.0, 0.0), 0.2)])
def test_moved_or_turned_object_moves(motion, turn):
    rng = np.random.default_rng(1)
    dp, dr = pose_change(_track(rng, 2000, np.array(motion), turn), 50)
    assert dp > 0.005 or dr > 0.06
    assert dp == pytest.approx(np.linalg.norm(motion), abs=0.004)
    assert dr == pytest.approx(turn, abs=0.03)


def test_static_pose_never_moves():
    assert pose_change(np.eye(4), 10) == (0.0, 0.0)


def _arc(rng, n=600):
    t = rng.uniform(0.0, 2.0, n)
    r = 0.3 + rng.uniform(0, 0.01, n)
    return np.column_stack([r * np.cos(t), r * np.sin(t), rng.uniform(0, 0.02, n)])


@pytest.mark.parametrize("shape", ["arc", "blob"])
def test_screened_fit_holds_every_point_and_is_no_worse_than_the_hull(shape):
    rng = np.random.default_rng(2)
    P = _arc(rng) if shape == "arc" else rng.normal(0, 0.01, (600, 3))
    kinds = ("box", "cylinder", "sphere", "cone", "convex_hull")
    region = region_from_dict(_fit_region(P, kinds, {}))
    assert np.all(region.contains(P))
    hull = fit_best(P, kinds=("convex_hull",)).surface_area()
    assert region.surface_area() <= hull * (1 + 1e-3)  # the dict form rounds to 1 µm
    if shape == "arc":
        # A thin curved band: a cylinder sector is far smaller than its hull, and the screened
        # search finds one within the refinement ratio of what a full fit finds.
        full = fit_best(P, kinds=("cylinder",)).surface_area()
        assert region.kind != "convex_hull"
        assert region.surface_area() <= REFINE_RATIO * full


def test_noise_margin_follows_the_frames_noise():
    from pbd.constraints import OrientationConstraint, PositionConstraint
    from pbd.learning import DeduceParams
    from pbd.learning._deduce import _noise_margin
    from pbd.regions import Hypercube

    p = DeduceParams()
    box = Hypercube([0.0] * 3, [0.0] * 3, [0.0] * 3)
    vals = np.array([[0.3, 0.0, 0.0], [0.0, 0.4, 0.0]])
    pos = PositionConstraint(id="a", frames=("right/wrist", "cup/top", "cup/top"), region=box)
    # wrist tracker + vision position, vision orientation times the 0.4 m lever, 3 sigma
    want = 3 * (0.18e-3 + 1e-3 + 0.0087 * 0.4)
    assert _noise_margin(pos, vals, {"cup"}, {}, p) == pytest.approx(want)
    # An untracked (static) object and the world carry no noise.
    assert _noise_margin(pos, vals, set(), {}, p) == pytest.approx(3 * 0.18e-3)
    ori = OrientationConstraint(id="b", frames=("cup/top", "world", "world"), region=box)
    assert _noise_margin(ori, vals, {"cup"}, {}, p) == pytest.approx(3 * 0.0087)
    assert _noise_margin(ori, vals, {"cup"}, {}, DeduceParams(noise_sigmas=0)) == 0.0
    # A start frame and a contact frame have the noise of what they are frozen from / fixed to.
    start = PositionConstraint(id="c", frames=("world", "start@n1/cup/top", "world"), region=box)
    assert _noise_margin(start, vals, {"cup"}, {}, p) == pytest.approx(3 * 1e-3)
    contact = PositionConstraint(id="d", frames=("world", "contact/x@cup/s0", "world"), region=box)
    assert _noise_margin(contact, vals, {"cup"}, {"contact/x@cup/s0": "cup"}, p) == pytest.approx(
        3 * 1e-3
    )


def test_hull_with_a_margin_larger_than_itself_samples_inside():
    from pbd.regions import ConvexHull

    rng = np.random.default_rng(4)
    h = ConvexHull(rng.normal(size=(30, 3)) * 1e-3, margin=0.01)
    S = h.sample(500, rng)
    assert S.shape == (500, 3) and np.all(h.contains(S))
    assert np.linalg.norm(S, axis=1).max() > 0.005  # the margin ball is used, not just the hull


@pytest.mark.parametrize(
    "opts, match",
    [
        ({"max_vertices": -3}, "max_vertices"),
        ({"method": "bogus"}, "method"),
        ({"vertices": 10}, "unknown convex-hull option"),
    ],
)
def test_bad_hull_options_are_refused_when_the_parameters_are_read(opts, match):
    from pbd._errors import PbdError
    from pbd.learning import DeduceParams

    with pytest.raises(PbdError, match=match) as info:
        DeduceParams.from_mapping({"fit_options": {"convex_hull": opts}})
    assert "params.deduce.fit_options.convex_hull" in str(info.value)
