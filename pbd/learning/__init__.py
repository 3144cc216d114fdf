"""Learning from demonstrations (DESIGN.md §5; thesis §4): grasp classification (§4.1.2) and the
ingest of recordings into derived streams (§4.1.2, DESIGN §4.2)."""

from pbd.learning._grasp_classifier import (
    GRASP_PROTOTYPES,
    NON_GRASP_CLASSES,
    GraspClassifier,
    synthesize_postures,
)
from pbd.learning._ingest import (
    ContactBody,
    IngestReport,
    compute_contacts,
    default_grasp_classifier,
    hand_fk,
    ingest,
    resolve_task,
    run_ingest,
    task_params,
)

__all__ = [
    "ContactBody",
    "IngestReport",
    "compute_contacts",
    "default_grasp_classifier",
    "hand_fk",
    "ingest",
    "resolve_task",
    "run_ingest",
    "task_params",
    "GRASP_PROTOTYPES",
    "NON_GRASP_CLASSES",
    "GraspClassifier",
    "synthesize_postures",
]

# --- segmentation, contact frames (§4.1.3, §4.2.1–4.2.2) -------------------------------------
from pbd.learning._contact_frames import (  # noqa: E402
    ContactFrame,
    ContactFrameSet,
    contact_frame_id,
    frame_from_contact_points,
    learn_contact_frames,
)
from pbd.learning._segment import (  # noqa: E402
    NOMINAL_NOISE,
    DemoSegmentation,
    SegmentationPoint,
    SegmentationResult,
    Segmenter,
    cluster_times,
    dtw_path,
    estimate_noise,
    noise_thresholds,
    segmentation_scores,
)
from pbd.learning._segment_io import (  # noqa: E402
    load_segmentation,
    save_contact_frames,
    save_segmentation,
)

__all__ += [
    "NOMINAL_NOISE",
    "ContactFrame",
    "ContactFrameSet",
    "DemoSegmentation",
    "SegmentationPoint",
    "SegmentationResult",
    "Segmenter",
    "cluster_times",
    "contact_frame_id",
    "dtw_path",
    "estimate_noise",
    "frame_from_contact_points",
    "learn_contact_frames",
    "load_segmentation",
    "noise_thresholds",
    "save_contact_frames",
    "save_segmentation",
    "segmentation_scores",
]

# --- deduction of the preliminary model (§4.2.3–4.2.4) ----------------------------------------
from pbd.learning._deduce import (  # noqa: E402
    DEFAULT_KINDS,
    DeduceParams,
    DeductionReport,
    DemoSet,
    deduce,
    deduce_with_report,
    prepare_demos,
    training_violations,
)
from pbd.learning._deduce_io import as_contact_frame_specs, load_contact_frame_specs  # noqa: E402
from pbd.learning._deduce_state import (  # noqa: E402
    ContactFrameSpec,
    DemoWorld,
    build_demo_world,
    demo_scene,
    hand_body_frame,
    object_shapes,
    start_frame_id,
)
from pbd.learning._deduce_synth import synthetic_pick_place  # noqa: E402
from pbd.learning._labels import (  # noqa: E402
    DELTA_CONTACT,
    SET1_LABELS,
    SET2_LABELS,
    HandObservation,
    SegmentLabel,
    label_from_predicates,
    vote_label,
)

__all__ += [
    "DEFAULT_KINDS",
    "DELTA_CONTACT",
    "SET1_LABELS",
    "SET2_LABELS",
    "ContactFrameSpec",
    "DeduceParams",
    "DeductionReport",
    "DemoSet",
    "DemoWorld",
    "HandObservation",
    "SegmentLabel",
    "as_contact_frame_specs",
    "object_shapes",
    "build_demo_world",
    "deduce",
    "deduce_with_report",
    "demo_scene",
    "hand_body_frame",
    "label_from_predicates",
    "load_contact_frame_specs",
    "prepare_demos",
    "start_frame_id",
    "synthetic_pick_place",
    "training_violations",
    "vote_label",
]
