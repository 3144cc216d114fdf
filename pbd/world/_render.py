"""Pictures of scenes: pybullet DIRECT + TinyRenderer (no GPU, no display) saved with Pillow.

Every instance is exported to URDF (:func:`export_urdf`) and loaded with a fixed base at its
world pose; articulated joints are set to the scene's values. A robot is optional and passed as a
URDF path, base pose and joint values, so rendering does not depend on the robot library. The
segmentation mask tells how many pixels of each instance are visible, which the tests use to
check that every object is in view.

The default camera looks from behind the robot's right shoulder, from above, at the centre of the
bounding box of the task objects (furniture such as tables only when nothing else is there), at a
distance that fits that box into the field of view.
"""

from __future__ import annotations

import math
import os
import tempfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray
from PIL import Image

from pbd._errors import PbdError
from pbd.spatial import pq_from_transform, transform_from_pose
from pbd.world._scene import Scene
from pbd.world._urdf_export import export_urdf


@dataclass(frozen=True)
class Camera:
    """A look-at camera.

    Attributes
    ----------
    target : tuple of float or None
        Point looked at (m); ``None``: centre of the scene's objects.
    distance : float or None
        Eye-target distance (m); ``None``: fit the objects into the view.
    yaw, pitch : float
        Direction from the target to the eye: azimuth about world z from +x, and elevation
        (radians).
    fov : float
        Vertical field of view (degrees).
    """

    target: tuple[float, float, float] | None = None
    distance: float | None = None
    yaw: float = math.radians(200.0)
    pitch: float = math.radians(35.0)
    fov: float = 50.0


@dataclass(frozen=True)
class RenderResult:
    """What :func:`render_scene` wrote.

    Attributes
    ----------
    path : Path
        The PNG.
    pixels : Mapping[str, int]
        Visible pixels per instance name (and ``"robot"`` when one was drawn).
    """

    path: Path
    pixels: Mapping[str, int]


def _search_paths() -> list[str]:
    import pybullet_data

    paths = [pybullet_data.getDataPath()]
    try:
        import example_robot_data  # noqa: F401  (ships URDFs under cmeel.prefix/share)
    except ImportError:  # pragma: no cover - optional data package
        return paths
    share = Path(pybullet_data.getDataPath()).parent / "cmeel.prefix" / "share"
    if share.is_dir():
        paths.append(str(share))
    return paths


def _set_joints(client, uid: int, values: Mapping[str, float], what: str) -> None:
    index = {}
    for i in range(client.getNumJoints(uid)):
        index[client.getJointInfo(uid, i)[1].decode()] = i
    for name, v in values.items():
        if name not in index:
            raise PbdError(f"{what} has no joint {name!r}")
        client.resetJointState(uid, index[name], float(v))


def _auto_camera(client, uids: list[int], cam: Camera) -> tuple[NDArray, NDArray]:
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for uid in uids:
        for link in range(-1, client.getNumJoints(uid)):
            a, b = client.getAABB(uid, link)
            lo, hi = np.minimum(lo, a), np.maximum(hi, b)
    target = np.asarray(cam.target) if cam.target is not None else (lo + hi) / 2
    if cam.distance is not None:
        dist = cam.distance
    else:
        radius = 0.5 * float(np.linalg.norm(hi - lo))
        dist = max(0.5, 1.15 * radius / math.sin(math.radians(cam.fov) / 2))
    d = np.array(
        [
            math.cos(cam.pitch) * math.cos(cam.yaw),
            math.cos(cam.pitch) * math.sin(cam.yaw),
            math.sin(cam.pitch),
        ]
    )
    return target + dist * d, target


def render_scene(
    scene: Scene,
    out_png: str | os.PathLike[str],
    robot_urdf: str | os.PathLike[str] | None = None,
    base_pose: ArrayLike | None = None,
    q: Mapping[str, float] | None = None,
    width: int = 640,
    height: int = 480,
    camera: Camera | None = None,
    cache_dir: str | os.PathLike[str] | None = None,
) -> RenderResult:
    """Render a scene (and optionally a robot) to a PNG.

    Parameters
    ----------
    scene : Scene
    out_png : path-like
        Written atomically.
    robot_urdf : path-like, optional
        URDF of a robot to draw.
    base_pose : array_like, optional
        Robot base pose, ``(4, 4)`` or a pose vector ``(6,)``; default the scene's robot base.
    q : Mapping[str, float], optional
        Robot joint values by joint name.
    width, height : int
        Image size in pixels.
    camera : Camera, optional
        Default :class:`Camera` ().
    cache_dir : path-like, optional
        Where object URDFs are exported (reused across calls); default a temporary directory.

    Returns
    -------
    RenderResult
    """
    import pybullet
    from pybullet_utils.bullet_client import BulletClient

    cam = camera or Camera()
    out_png = Path(out_png)
    tmp = None
    if cache_dir is None:
        tmp = tempfile.TemporaryDirectory(prefix="pbd-urdf-")
        cache_dir = tmp.name
    client = BulletClient(connection_mode=pybullet.DIRECT)
    try:
        for p in _search_paths():
            client.setAdditionalSearchPath(p)
        client.loadURDF("plane.urdf")
        poses = scene.object_poses()
        models = scene.models
        uids: dict[str, int] = {}
        for name, model in models.items():
            pos, quat = pq_from_transform(poses[name])
            urdf = export_urdf(model, cache_dir)
            uids[name] = client.loadURDF(
                str(urdf),
                basePosition=pos.tolist(),
                baseOrientation=quat.tolist(),
                useFixedBase=True,
            )
            joints = {
                j.name: scene.joint_values.get(f"{name}/{j.name}", j.default) for j in model.joints
            }
            _set_joints(client, uids[name], joints, f"object {name!r}")
        if robot_urdf is not None:
            if base_pose is None:
                T = scene.robot.T_world_base
            else:
                b = np.asarray(base_pose, dtype=np.float64)
                T = b if b.shape == (4, 4) else transform_from_pose(b)
            pos, quat = pq_from_transform(T)
            try:
                uids["robot"] = client.loadURDF(
                    str(robot_urdf),
                    basePosition=pos.tolist(),
                    baseOrientation=quat.tolist(),
                    useFixedBase=True,
                )
            except pybullet.error as exc:
                msg = f"pybullet cannot load the robot: {exc}"
                raise PbdError(msg, file=str(robot_urdf)) from exc
            _set_joints(client, uids["robot"], dict(q or {}), f"robot {robot_urdf}")
        # Frame the task objects (and the robot); furniture only when nothing else is there.
        focus = [
            uids[n] for n, m in models.items() if m.category != "furniture" or m.articulated
        ] or [uids[n] for n in models]
        if "robot" in uids:
            focus.append(uids["robot"])
        eye, target = _auto_camera(client, focus, cam)
        view = client.computeViewMatrix(eye.tolist(), target.tolist(), [0.0, 0.0, 1.0])
        proj = client.computeProjectionMatrixFOV(cam.fov, width / height, 0.02, 20.0)
        _, _, rgba, _, seg = client.getCameraImage(
            width,
            height,
            view,
            proj,
            renderer=pybullet.ER_TINY_RENDERER,
            lightDirection=[0.4, -0.6, 1.0],
            shadow=0,
        )
        rgb = np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3]
        seg = np.asarray(seg).reshape(height, width)
        counts = {name: int(np.count_nonzero(seg == uid)) for name, uid in uids.items()}
    finally:
        client.disconnect()
        if tmp is not None:
            tmp.cleanup()
    out_png.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_png = tempfile.mkstemp(dir=out_png.parent, prefix=f".{out_png.name}.", suffix=".png")
    os.close(fd)
    try:
        Image.fromarray(rgb).save(tmp_png, format="PNG")
        os.replace(tmp_png, out_png)
    except BaseException:
        Path(tmp_png).unlink(missing_ok=True)
        raise
    return RenderResult(out_png, MappingProxyType(counts))
