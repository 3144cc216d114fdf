"""Physics simulation of plans: pybullet worlds, replay, execution checks (§3.4.4, DESIGN §6).

* :class:`PhysicsWorld` builds a pybullet DIRECT world of a scene and a robot (objects exported
  with :func:`pbd.world.export_urdf`, robot URDF at its base pose, gravity, friction) and renders
  it with TinyRenderer.
* :func:`replay` executes a :class:`pbd.io.Plan` with the joint position controller, grasps
  as fixed constraints, and reports tracking errors, object poses, unexpected contacts and
  whether the goal was reached (:class:`ReplayResult`).
* :func:`check_constraints` checks constraint sets over time windows on the replayed states
  (:class:`ReplayStateBuilder` builds them).
* :func:`robot_link_poses` / :func:`write_robot_plan` fill in the robot's link transforms of a
  plan file.
"""

from pbd.simulation._check import (
    ConstraintCheck,
    ConstraintOutcome,
    ReplayStateBuilder,
    StateBuilder,
    check_constraints,
    robot_link_poses,
    write_robot_plan,
)
from pbd.simulation._replay import (
    POSITION_GAIN,
    VELOCITY_GAIN,
    ContactEvent,
    ReplayResult,
    relative_pose_error,
    replay,
)
from pbd.simulation._world import (
    FLOOR,
    FRICTION,
    GRAVITY,
    ROBOT,
    TIME_STEP,
    BodyContact,
    PhysicsWorld,
    load_scene_text,
    object_cache_dir,
)

__all__ = [
    "FLOOR",
    "FRICTION",
    "GRAVITY",
    "POSITION_GAIN",
    "ROBOT",
    "TIME_STEP",
    "VELOCITY_GAIN",
    "BodyContact",
    "ConstraintCheck",
    "ConstraintOutcome",
    "ContactEvent",
    "PhysicsWorld",
    "ReplayResult",
    "ReplayStateBuilder",
    "StateBuilder",
    "check_constraints",
    "load_scene_text",
    "object_cache_dir",
    "relative_pose_error",
    "replay",
    "robot_link_poses",
    "write_robot_plan",
]
