"""Bodies in space: object database, scenes, frame trees, robots, the human hand, kinematics,
collision, contacts and grasp quality (DESIGN.md §4.4, §6, §7; thesis §3.1.2, §4.1, §5.1).

This file is shared by several modules; each keeps to its own section below.
"""

from pbd.world._geometry import Shape, ShapeKind

__all__ = ["Shape", "ShapeKind"]

# --- objects, scenes, frame tree, URDF export, rendering -------------------------------------
from pbd.world._frames import WORLD, FrameTree  # noqa: E402
from pbd.world._objects import (  # noqa: E402
    DEFAULT_OBJECTS_PATH,
    ObjectDatabase,
    ObjectJoint,
    ObjectLink,
    ObjectModel,
    load_object,
    load_objects,
)
from pbd.world._render import Camera, RenderResult, render_scene  # noqa: E402
from pbd.world._scene import (  # noqa: E402
    SCENES_DIR,
    Distribution,
    Placement,
    RobotPlacement,
    Scene,
    load_scene,
    scene_path,
)
from pbd.world._urdf_export import export_urdf  # noqa: E402

__all__ += [
    "DEFAULT_OBJECTS_PATH",
    "SCENES_DIR",
    "WORLD",
    "Camera",
    "Distribution",
    "FrameTree",
    "ObjectDatabase",
    "ObjectJoint",
    "ObjectLink",
    "ObjectModel",
    "Placement",
    "RenderResult",
    "RobotPlacement",
    "Scene",
    "export_urdf",
    "load_object",
    "load_objects",
    "load_scene",
    "render_scene",
    "scene_path",
]

# --- robots, human hand, kinematics -----------------------------------------------------------
from pbd.world._hand import (  # noqa: E402
    FINGERS,
    HAND_LENGTH,
    POSTURES,
    SEGMENT_COEFFICIENTS,
    HumanHand,
)
from pbd.world._kinematics import IKResult, Kinematics, KinematicTree  # noqa: E402
from pbd.world._robots import (  # noqa: E402
    Robot,
    RobotFrame,
    example_robot_data_dir,
    generated_urdf_text,
    list_robots,
    load_robot,
    regenerate_urdf,
)

__all__ += [
    "FINGERS",
    "HAND_LENGTH",
    "IKResult",
    "KinematicTree",
    "Kinematics",
    "POSTURES",
    "SEGMENT_COEFFICIENTS",
    "HumanHand",
    "Robot",
    "RobotFrame",
    "example_robot_data_dir",
    "generated_urdf_text",
    "list_robots",
    "load_robot",
    "regenerate_urdf",
]


# --- collision, distance, contacts, grasp quality ---------------------------------------------
from pbd.world._collision import CollisionWorld, DistanceResult, fcl_geometry  # noqa: E402
from pbd.world._contacts import (  # noqa: E402
    CONTACT_THRESHOLD,
    Contact,
    contacts_over_time,
    find_contacts,
)
from pbd.world._grasp import (  # noqa: E402
    HandClosing,
    close_hand,
    friction_cone_edges,
    grasp_quality,
    grasp_wrenches,
    max_radius,
    wrench_space_epsilon,
)

__all__ += [
    "CONTACT_THRESHOLD",
    "CollisionWorld",
    "Contact",
    "DistanceResult",
    "HandClosing",
    "close_hand",
    "contacts_over_time",
    "fcl_geometry",
    "find_contacts",
    "friction_cone_edges",
    "grasp_quality",
    "grasp_wrenches",
    "max_radius",
    "wrench_space_epsilon",
]
