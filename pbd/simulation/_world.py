"""A pybullet world of one scene and one robot (thesis §3.4.4: planning with dynamics simulation).

The thesis executes plans in ODE through OpenRAVE with a position controller that mimics the
real robot's; here pybullet (DIRECT, no display) plays that part. The world is built from the
same records the planner uses:

* the floor is pybullet's ``plane.urdf``;
* every scene instance is exported with :func:`pbd.world.export_urdf` into a cache directory
  (``$PBD_CACHE_DIR/objects`` or ``~/.cache/pbd/objects``, keyed by the object's digest) and
  loaded at its scene pose. Furniture and obstacles get a fixed base (the joints of articulated
  furniture such as a fridge door still move, with the database's joint friction); every other
  object is a free body with its database mass, so a push or a slip shows up in the replay. That
  includes articulated objects that are not furniture (a bottle with a screw cap): a fixed base
  would anchor them to the world, and a grasp constraint on one would hold the arm in place;
* the robot URDF is loaded with a fixed base at ``scene.robot.T_world_base`` and set to the
  scene's (or the robot's home) configuration;
* gravity 9.81 m/s^2 along -z, a fixed time step of 1/240 s (pybullet's default, so results are
  deterministic for a given plan), and a lateral friction coefficient of 1.0 on every body.

pybullet reports and sets base poses at the centre of mass (the URDF inertial frame) while scene
and plan poses are URDF link frames; :meth:`PhysicsWorld.object_pose` and
:meth:`PhysicsWorld.set_object_pose` convert with each body's local inertial frame.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.io import Plan, region_shapes
from pbd.spatial import invert_transform, pq_from_transform, transform_from_pq
from pbd.world import Camera, ObjectDatabase, Robot, Scene, export_urdf, load_scene

if TYPE_CHECKING:
    from pbd.simulation._replay import ReplayResult

#: Simulation time step, s (pybullet's default; fixed for determinism).
TIME_STEP = 1.0 / 240.0
GRAVITY = 9.81
FRICTION = 1.0
FLOOR = "floor"
ROBOT = "robot"


def object_cache_dir() -> Path:
    """Where exported object URDFs are kept (``$PBD_CACHE_DIR/objects`` or ``~/.cache/pbd``)."""
    return Path(os.environ.get("PBD_CACHE_DIR", Path.home() / ".cache" / "pbd")) / "objects"


@dataclass(frozen=True)
class BodyContact:
    """One pybullet contact point between two named bodies.

    Attributes
    ----------
    body_a, link_a, body_b, link_b : str
        Body names (``robot``, an instance name, ``floor``) and link names (``base`` for a
        body's root link).
    distance : float
        Signed distance, m (negative: penetration).
    position : tuple of float
        Contact point on body a, world frame, m.
    """

    body_a: str
    link_a: str
    body_b: str
    link_b: str
    distance: float
    position: tuple[float, float, float]


def _pq(T: NDArray[np.float64]) -> tuple[list[float], list[float]]:
    p, q = pq_from_transform(T)
    return p.tolist(), q.tolist()


class PhysicsWorld:
    """pybullet world of a scene with a robot (see the module docstring for the choices).

    Parameters
    ----------
    scene : Scene
    robot : Robot
    gui : bool
        Open pybullet's GUI instead of DIRECT (needs a display).
    cache_dir : path-like, optional
        Directory for exported object URDFs (default :func:`object_cache_dir`).
    time_step : float
        Simulation step, s.
    friction : float
        Lateral friction coefficient of every body.
    q0 : array_like, shape (dof,), optional
        Initial robot configuration; default the scene's configuration over the robot's home.

    Notes
    -----
    Use as a context manager or call :meth:`close`; each world owns one pybullet client.
    """

    def __init__(
        self,
        scene: Scene,
        robot: Robot,
        *,
        gui: bool = False,
        cache_dir: str | os.PathLike[str] | None = None,
        time_step: float = TIME_STEP,
        friction: float = FRICTION,
        q0: ArrayLike | None = None,
    ) -> None:
        import pybullet
        import pybullet_data
        from pybullet_utils.bullet_client import BulletClient

        self.pb = pybullet
        self.scene = scene
        self.robot = robot
        self.time_step = float(time_step)
        # Released object uid -> (robot link, object link) pairs still overlapping (detach).
        self._overlapping: dict[int, set[tuple[int, int]]] = {}
        self.client = BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
        c = self.client
        try:
            c.setAdditionalSearchPath(pybullet_data.getDataPath())
            c.setTimeStep(self.time_step)
            c.setGravity(0.0, 0.0, -GRAVITY)
            cache = Path(cache_dir) if cache_dir is not None else object_cache_dir()
            self.bodies: dict[str, int] = {FLOOR: c.loadURDF("plane.urdf")}
            self.fixed: dict[str, bool] = {FLOOR: True}
            poses = scene.object_poses()
            for pl in scene.placements:
                model = scene.models[pl.name]
                # Not ``model.articulated``: a bottle's cap joint does not make it furniture.
                fixed = pl.obstacle or model.category == "furniture"
                p, q = _pq(poses[pl.name])
                uid = c.loadURDF(
                    str(export_urdf(model, cache)),
                    basePosition=p,
                    baseOrientation=q,
                    useFixedBase=fixed,
                    flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
                )
                self.bodies[pl.name] = uid
                self.fixed[pl.name] = fixed
                for j in model.joints:
                    v = scene.joint_values.get(f"{pl.name}/{j.name}", j.default)
                    c.resetJointState(uid, self._joint_index(uid)[j.name], float(v))
                    # Joints of objects are passive: switch off the default velocity motor.
                    c.setJointMotorControl2(
                        uid,
                        self._joint_index(uid)[j.name],
                        pybullet.VELOCITY_CONTROL,
                        force=float(j.friction),
                    )
            p, q = _pq(scene.robot.T_world_base)
            try:
                self.robot_id = c.loadURDF(
                    str(robot.urdf_path), basePosition=p, baseOrientation=q, useFixedBase=True
                )
            except pybullet.error as exc:
                raise PbdError(
                    f"pybullet cannot load the robot: {exc}", file=str(robot.urdf_path)
                ) from exc
            self.bodies[ROBOT] = self.robot_id
            self.fixed[ROBOT] = True
            self.names = {uid: name for name, uid in self.bodies.items()}
            jidx = self._joint_index(self.robot_id)
            missing = [j for j in robot.joint_names if j not in jidx]
            if missing:
                raise PbdError(f"robot URDF lacks joints {', '.join(missing)}")
            self.joint_ids = [jidx[j] for j in robot.joint_names]
            self.link_ids = self._link_index(self.robot_id)
            info = [c.getJointInfo(self.robot_id, i) for i in self.joint_ids]
            self.max_forces = np.array([float(x[10]) if x[10] > 0 else 100.0 for x in info])
            for uid in self.bodies.values():
                for link in range(-1, c.getNumJoints(uid)):
                    c.changeDynamics(uid, link, lateralFriction=friction)
            self._com = {
                name: self._local_inertial(uid)
                for name, uid in self.bodies.items()
                if name != ROBOT
            }
            if q0 is None:
                q = np.array(robot.home, dtype=np.float64)
                for name, v in scene.robot.configuration.items():
                    q[robot.joint_index(name)] = v
            else:
                q = np.asarray(q0, dtype=np.float64)
            self.set_configuration(q)
            self._visuals: list[int] = []
        except BaseException:
            c.disconnect()
            raise

    # --- lifecycle --------------------------------------------------------------------------

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if getattr(self, "client", None) is not None:
            try:
                self.client.disconnect()
            except self.pb.error:
                pass
            self.client = None  # type: ignore[assignment]

    def __enter__(self) -> PhysicsWorld:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()

    # --- indices ----------------------------------------------------------------------------

    def _joint_index(self, uid: int) -> dict[str, int]:
        c = self.client
        return {c.getJointInfo(uid, i)[1].decode(): i for i in range(c.getNumJoints(uid))}

    def _link_index(self, uid: int) -> dict[str, int]:
        c = self.client
        out = {c.getBodyInfo(uid)[0].decode(): -1}
        for i in range(c.getNumJoints(uid)):
            out[c.getJointInfo(uid, i)[12].decode()] = i
        return out

    def _local_inertial(self, uid: int) -> NDArray[np.float64]:
        info = self.client.getDynamicsInfo(uid, -1)
        return transform_from_pq(np.array(info[3]), np.array(info[4]))

    def link_name(self, uid: int, link: int) -> str:
        """Name of link ``link`` of body ``uid`` (``base`` for the root of an object)."""
        if link < 0:
            return self.client.getBodyInfo(uid)[0].decode() if uid == self.robot_id else "base"
        return self.client.getJointInfo(uid, link)[12].decode()

    def robot_link(self, frame: str) -> tuple[int, NDArray[np.float64]]:
        """pybullet link index and ``T_link_frame`` of a robot link or named frame."""
        if frame in self.robot.frames:
            f = self.robot.frames[frame]
            return self.link_ids[f.link], np.asarray(f.T_link_frame)
        if frame in self.link_ids:
            return self.link_ids[frame], np.eye(4)
        raise PbdError(f"robot {self.robot.name!r} has no link or frame {frame!r}")

    # --- state ------------------------------------------------------------------------------

    def set_configuration(self, q: ArrayLike) -> None:
        """Reset the robot joints to ``q`` ``(dof,)`` (zero velocity)."""
        q = np.asarray(q, dtype=np.float64).reshape(-1)
        if q.size != len(self.joint_ids):
            raise ValueError(
                f"configuration must have shape ({len(self.joint_ids)},), got {q.shape}"
            )
        for i, v in zip(self.joint_ids, q.tolist(), strict=True):
            self.client.resetJointState(self.robot_id, i, v, 0.0)

    def configuration(self) -> NDArray[np.float64]:
        """Current robot joint positions ``(dof,)``."""
        states = self.client.getJointStates(self.robot_id, self.joint_ids)
        return np.array([s[0] for s in states], dtype=np.float64)

    def set_object_pose(self, name: str, T: ArrayLike) -> None:
        """Place instance ``name``'s object frame at world pose ``T`` ``(4, 4)``, at rest."""
        uid = self._body(name)
        p, q = _pq(np.asarray(T, dtype=np.float64) @ self._com[name])
        self.client.resetBasePositionAndOrientation(uid, p, q)
        self.client.resetBaseVelocity(uid, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def object_pose(self, name: str) -> NDArray[np.float64]:
        """World pose ``(4, 4)`` of instance ``name``'s object frame."""
        p, q = self.client.getBasePositionAndOrientation(self._body(name))
        return transform_from_pq(np.array(p), np.array(q)) @ invert_transform(self._com[name])

    def robot_frame_pose(self, frame: str) -> NDArray[np.float64]:
        """World pose ``(4, 4)`` of a robot link or named frame (current joint positions)."""
        link, T_lf = self.robot_link(frame)
        if link < 0:
            p, q = self.client.getBasePositionAndOrientation(self.robot_id)
            T_com = self._local_inertial(self.robot_id)
            return transform_from_pq(np.array(p), np.array(q)) @ invert_transform(T_com) @ T_lf
        s = self.client.getLinkState(self.robot_id, link, computeForwardKinematics=True)
        return transform_from_pq(np.array(s[4]), np.array(s[5])) @ T_lf

    def _body(self, name: str) -> int:
        if name not in self.bodies or name == ROBOT:
            raise PbdError(f"scene {self.scene.name!r} has no object {name!r}")
        return self.bodies[name]

    # --- contacts ---------------------------------------------------------------------------

    def contacts(self, body: str = ROBOT, tol: float = 0.0) -> list[BodyContact]:
        """Contact points of ``body`` with every other body after the last simulation step.

        Only points with signed distance <= ``tol`` (m) are returned.
        """
        uid = self.bodies[body]
        out = []
        for cp in self.client.getContactPoints(bodyA=uid):
            if cp[2] == uid or cp[8] > tol:
                continue
            out.append(
                BodyContact(
                    body,
                    self.link_name(uid, cp[3]),
                    self.names.get(cp[2], str(cp[2])),
                    self.link_name(cp[2], cp[4]),
                    float(cp[8]),
                    tuple(float(v) for v in cp[5]),  # type: ignore[arg-type]
                )
            )
        return out

    def closest(self, body_a: str, body_b: str, max_distance: float = 0.05) -> float:
        """Smallest signed distance between two bodies within ``max_distance`` (else inf), m."""
        pts = self.client.getClosestPoints(
            self.bodies[body_a], self.bodies[body_b], distance=max_distance
        )
        return min((float(p[8]) for p in pts), default=math.inf)

    # --- grasps -----------------------------------------------------------------------------

    def attach(self, name: str, frame: str, max_force: float = 1e4) -> int:
        """Fix object ``name`` to robot link/frame ``frame`` at their current relative pose.

        Collisions between the object and the robot are switched off while attached (the hand
        model's fingers may overlap the object at the grasp), and the object is made weightless
        relative to the grasp by the constraint's force limit ``max_force`` (N).

        Returns the pybullet constraint id.
        """
        uid = self._body(name)
        link, _ = self.robot_link(frame)
        c = self.client
        # pybullet constraint frames are relative to the centre-of-mass frames of both links.
        if link < 0:
            pa, qa = c.getBasePositionAndOrientation(self.robot_id)
        else:
            s = c.getLinkState(self.robot_id, link, computeForwardKinematics=True)
            pa, qa = s[0], s[1]
        pb_, qb = c.getBasePositionAndOrientation(uid)
        T_rel = invert_transform(transform_from_pq(np.array(pa), np.array(qa))) @ transform_from_pq(
            np.array(pb_), np.array(qb)
        )
        p, q = _pq(T_rel)
        cid = c.createConstraint(
            self.robot_id,
            link,
            uid,
            -1,
            self.pb.JOINT_FIXED,
            [0.0, 0.0, 0.0],
            parentFramePosition=p,
            childFramePosition=[0.0, 0.0, 0.0],
            parentFrameOrientation=q,
            childFrameOrientation=[0.0, 0.0, 0.0, 1.0],
        )
        c.changeConstraint(cid, maxForce=float(max_force))
        self._overlapping.pop(uid, None)
        self._set_robot_collision(uid, False)
        return cid

    def detach(self, name: str, constraint_id: int) -> None:
        """Remove a grasp constraint; collisions between object and robot come back link pair
        by link pair as soon as the pair does not overlap.

        The hand model's fingers close into the object at a grasp (attach switches their
        collisions off). Switching an overlapping pair back on at the release makes pybullet
        push the two apart within a step: in the learned pour-in replays that flung the
        released bottle 1-2° off its resting pose. Pairs that overlap at the release are
        switched on by :meth:`step` once they are apart (the fingers open).
        """
        c = self.client
        c.removeConstraint(constraint_id)
        uid = self._body(name)
        pending = set()
        for link in range(-1, c.getNumJoints(self.robot_id)):
            for ol in range(-1, c.getNumJoints(uid)):
                if c.getClosestPoints(self.robot_id, uid, 0.0, linkIndexA=link, linkIndexB=ol):
                    pending.add((link, ol))
                else:
                    c.setCollisionFilterPair(self.robot_id, uid, link, ol, 1)
        if pending:
            self._overlapping[uid] = pending
        else:
            self._overlapping.pop(uid, None)

    def _enable_separated(self) -> None:
        """Switch on the robot-object collision pairs left off at a release once apart."""
        c = self.client
        for uid, pairs in list(self._overlapping.items()):
            for link, ol in list(pairs):
                if not c.getClosestPoints(self.robot_id, uid, 0.0, linkIndexA=link, linkIndexB=ol):
                    c.setCollisionFilterPair(self.robot_id, uid, link, ol, 1)
                    pairs.discard((link, ol))
            if not pairs:
                del self._overlapping[uid]

    def _set_robot_collision(self, uid: int, enable: bool) -> None:
        c = self.client
        for link in range(-1, c.getNumJoints(self.robot_id)):
            for ol in range(-1, c.getNumJoints(uid)):
                c.setCollisionFilterPair(self.robot_id, uid, link, ol, int(enable))

    # --- drawing ----------------------------------------------------------------------------

    def add_region_visual(
        self,
        region: Mapping[str, Any],
        T_world_frame: ArrayLike,
        rgba: Sequence[float] = (0.1, 0.7, 0.3, 0.4),
    ) -> list[int]:
        """Draw a region dict (in its reference frame at ``T_world_frame``) as visual-only
        bodies (no collision, no mass); returns their body ids."""
        T = np.asarray(T_world_frame, dtype=np.float64)
        p, q = _pq(T)
        ids = []
        for shape in region_shapes(region):
            V, F = shape.mesh()
            if F.size == 0:
                continue
            vs = self.client.createVisualShape(
                self.pb.GEOM_MESH,
                vertices=V.tolist(),
                indices=F.reshape(-1).tolist(),
                rgbaColor=list(rgba),
            )
            ids.append(
                self.client.createMultiBody(
                    baseMass=0.0,
                    baseCollisionShapeIndex=-1,
                    baseVisualShapeIndex=vs,
                    basePosition=p,
                    baseOrientation=q,
                )
            )
        self._visuals.extend(ids)
        return ids

    def clear_visuals(self) -> None:
        """Remove every body added by :meth:`add_region_visual`."""
        for uid in self._visuals:
            self.client.removeBody(uid)
        self._visuals = []

    def auto_camera(self, camera: Camera | None = None) -> Camera:
        """``camera`` (default :class:`pbd.world.Camera`) with target and distance fixed to
        frame the robot and the non-furniture objects as they are now.

        Rendering a sequence with one fixed camera keeps the frames comparable.
        """
        cam = camera or Camera()
        c = self.client
        focus = [
            uid
            for name, uid in self.bodies.items()
            if name != FLOOR and (name == ROBOT or self.scene.models[name].category != "furniture")
        ]
        lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
        for uid in focus:
            for link in range(-1, c.getNumJoints(uid)):
                a, b = c.getAABB(uid, link)
                lo, hi = np.minimum(lo, a), np.maximum(hi, b)
        target = np.asarray(cam.target) if cam.target is not None else (lo + hi) / 2
        if cam.distance is not None:
            dist = float(cam.distance)
        else:
            radius = 0.5 * float(np.linalg.norm(hi - lo))
            dist = max(0.5, 1.1 * radius / math.sin(math.radians(cam.fov) / 2))
        return replace(cam, target=tuple(float(v) for v in target), distance=dist)

    def render(
        self, width: int = 640, height: int = 480, camera: Camera | None = None
    ) -> NDArray[np.uint8]:
        """An RGB image ``(height, width, 3)`` from TinyRenderer (no GPU, no display).

        Missing camera target or distance are filled in by :meth:`auto_camera`.
        """
        cam = camera or Camera()
        if cam.target is None or cam.distance is None:
            cam = self.auto_camera(cam)
        c = self.client
        target = np.asarray(cam.target, dtype=np.float64)
        d = np.array(
            [
                math.cos(cam.pitch) * math.cos(cam.yaw),
                math.cos(cam.pitch) * math.sin(cam.yaw),
                math.sin(cam.pitch),
            ]
        )
        eye = target + float(cam.distance) * d  # type: ignore[arg-type]
        view = c.computeViewMatrix(eye.tolist(), target.tolist(), [0.0, 0.0, 1.0])
        proj = c.computeProjectionMatrixFOV(cam.fov, width / height, 0.02, 20.0)
        _, _, rgba, _, _ = c.getCameraImage(
            width,
            height,
            view,
            proj,
            renderer=self.pb.ER_TINY_RENDERER,
            lightDirection=[0.4, -0.6, 1.0],
            shadow=0,
        )
        return np.asarray(rgba, dtype=np.uint8).reshape(height, width, 4)[:, :, :3].copy()

    def save_state(self) -> int:
        """Snapshot of every pose and velocity (pybullet ``saveState``), for the dynamics-mode
        planner's Extend (§3.4.4: restore the nearest node's simulation state, then run the
        controller). Grasp constraints are not part of the snapshot."""
        return int(self.client.saveState())

    def restore_state(self, state_id: int) -> None:
        """Return to a snapshot taken by :meth:`save_state`."""
        self.client.restoreState(stateId=int(state_id))

    def remove_state(self, state_id: int) -> None:
        """Free a snapshot."""
        self.client.removeState(int(state_id))

    def replay(self, plan: Plan, **options: Any) -> ReplayResult:
        """Execute ``plan`` in this world: :func:`pbd.simulation.replay` with ``options``."""
        from pbd.simulation._replay import replay

        return replay(self, plan, **options)

    def step(self) -> None:
        """One simulation step of :attr:`time_step` s."""
        self.client.stepSimulation()
        if self._overlapping:
            self._enable_separated()


def load_scene_text(text: str, where: str = "scene.yaml") -> Scene:
    """Load a scene from YAML text (a plan's ``scene.yaml`` attachment).

    The object database named in the text is used when it exists (absolute path); otherwise
    the repository's default database.

    Raises
    ------
    PbdError
        Invalid YAML or scene, naming ``where``.
    """
    import tempfile

    import yaml

    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise PbdError(f"invalid YAML: {exc}".splitlines()[0], file=where) from None
    db_path = doc.get("object_database") if isinstance(doc, dict) else None
    database = ObjectDatabase(db_path) if db_path and Path(db_path).is_file() else ObjectDatabase()
    with tempfile.TemporaryDirectory(prefix="pbd-scene-") as tmp:
        path = Path(tmp) / "scene.yaml"
        path.write_text(text, encoding="utf-8")
        try:
            return load_scene(path, database=database)
        except PbdError as exc:
            raise PbdError(exc.message, file=where, where=exc.where) from None
