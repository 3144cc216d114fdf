"""Demonstration recordings in MCAP: writing, reading (pbd JSON and ROS 2), resampling.

DESIGN §4.1 (raw recordings), §4.2 (derived streams), §8 (bad input); thesis §4.1.1–4.1.2
(sensors: magnetic wrist tracker, data gloves with 20 finger joints, fingertip tactile sensors,
stereo vision of objects).

* :class:`RecordingWriter` writes a demonstration atomically (JSON messages, jsonschema schemas,
  zstd chunks; Foxglove's well-known schemas where one fits so the file opens in Foxglove).
* :func:`read_recording` reads and checks it into a :class:`Recording` of numpy streams, or a
  ROS 2 MCAP through a topic-to-role table (:func:`read_ros2_recording`).
* :func:`resample` puts all streams on one clock with gap masks; :func:`write_derived` /
  :func:`read_derived` store the synchronized streams plus fingertip poses, contacts, grasp
  classes and velocities (DESIGN §4.2).
"""

from pbd.io._derived import Contacts, DerivedStreams, read_derived, write_derived
from pbd.io._errors import RecordingError
from pbd.io._reader import read_recording
from pbd.io._records import (
    FINGERS,
    HAND_JOINT_NAMES,
    MODALITIES,
    SIDES,
    ForceStream,
    Gap,
    JointStream,
    ObjectPosesStream,
    PoseStream,
    Recording,
    SyncedStreams,
)
from pbd.io._resample import DEFAULT_MAX_GAP, resample, stream_velocities
from pbd.io._ros2 import ROLES, read_ros2_recording, validate_topics
from pbd.io._schemas import SCHEMA_DIR, SCHEMA_NAMES, schema_text, validate_message
from pbd.io._writer import DEMO_CHANNELS, DEMO_SETS, JsonMcapWriter, RecordingWriter

__all__ = [
    "DEFAULT_MAX_GAP",
    "ROLES",
    "Contacts",
    "DerivedStreams",
    "read_derived",
    "read_ros2_recording",
    "resample",
    "stream_velocities",
    "validate_topics",
    "write_derived",
    "DEMO_CHANNELS",
    "DEMO_SETS",
    "FINGERS",
    "HAND_JOINT_NAMES",
    "MODALITIES",
    "SCHEMA_DIR",
    "SCHEMA_NAMES",
    "SIDES",
    "ForceStream",
    "Gap",
    "JointStream",
    "JsonMcapWriter",
    "ObjectPosesStream",
    "PoseStream",
    "Recording",
    "RecordingError",
    "RecordingWriter",
    "SyncedStreams",
    "read_recording",
    "schema_text",
    "validate_message",
]

# --- plans (DESIGN §4.5) ------------------------------------------------------------------------
from pbd.io._plan import (  # noqa: E402
    MAX_ANGLE,
    MAX_STEP,
    PLAN_CHANNELS,
    PLAN_METADATA_KEYS,
    ROBOT_DESCRIPTION_SCHEMA,
    Attachment,
    Plan,
    PlanFile,
    PlanRegion,
    RegionShape,
    densify,
    interpolate_poses,
    plan_metadata,
    read_plan,
    read_plan_file,
    region_shapes,
    scene_entity,
    step_sizes,
    write_plan,
)

__all__ += [
    "MAX_ANGLE",
    "MAX_STEP",
    "PLAN_CHANNELS",
    "PLAN_METADATA_KEYS",
    "ROBOT_DESCRIPTION_SCHEMA",
    "Attachment",
    "Plan",
    "PlanFile",
    "PlanRegion",
    "RegionShape",
    "densify",
    "interpolate_poses",
    "plan_metadata",
    "read_plan",
    "read_plan_file",
    "region_shapes",
    "scene_entity",
    "step_sizes",
    "write_plan",
]
