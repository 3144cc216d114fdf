"""The frame tree of a scene: world poses of object frames, vectorised over states (§3.1.2).

The entities of the thesis are coordinate frames attached to objects (opening, bottom, keys,
door shelves...). A frame id is ``<instance>/<frame>``; the bare instance name is the object
frame itself and ``world`` is the identity. Frames on a moving link of an articulated object
(the fridge door, §4.2.3 footnote) follow its joint, so the world pose of a frame is

    T_world_frame = T_world_object @ T_object_link(q) @ T_link_frame

evaluated for ``n`` states at once. Joint values are keyed ``<instance>/<joint>``.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from pbd._errors import PbdError
from pbd.spatial import check_transform, invert_transform
from pbd.world._objects import ObjectModel

WORLD = "world"


class FrameTree:
    """Resolves frame ids of scene instances to world poses.

    Parameters
    ----------
    models : Mapping[str, ObjectModel]
        Instance name to its object model.
    object_poses : Mapping[str, array_like], optional
        Default world poses ``(4, 4)`` per instance, used when a query gives none.
    joint_values : Mapping[str, float], optional
        Default joint values keyed ``<instance>/<joint>``; joints missing here take the model
        default.
    """

    def __init__(
        self,
        models: Mapping[str, ObjectModel],
        object_poses: Mapping[str, ArrayLike] | None = None,
        joint_values: Mapping[str, float] | None = None,
    ):
        self.models = MappingProxyType(dict(models))
        self.default_poses = MappingProxyType(
            {k: check_transform(v) for k, v in (object_poses or {}).items()}
        )
        self.default_joints = MappingProxyType(dict(joint_values or {}))
        self._index: dict[str, tuple[str, str | None, str | None, NDArray[np.float64]]] = {}
        for inst, m in self.models.items():
            self._index[inst] = (inst, None, None, np.eye(4))
            for fid, T in m.frames.items():
                local = fid.split("/", 1)[1]
                link = m.link(m.frame_links[fid])
                T_link_frame = invert_transform(link.T_object_link) @ T
                self._index[f"{inst}/{local}"] = (inst, fid, link.name, T_link_frame)
        for key in self.default_joints:
            self._split_joint(key)

    @property
    def frame_ids(self) -> tuple[str, ...]:
        """Every frame id the tree resolves (instances and their frames), sorted."""
        return tuple(sorted(self._index))

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Every joint of every instance as ``<instance>/<joint>``."""
        return tuple(f"{i}/{j.name}" for i, m in self.models.items() for j in m.joints)

    def __contains__(self, frame_id: object) -> bool:
        return frame_id == WORLD or frame_id in self._index

    def _split_joint(self, key: str) -> tuple[str, str]:
        inst, _, joint = key.partition("/")
        if inst not in self.models or not joint:
            raise PbdError(f"unknown joint {key!r}: expected <instance>/<joint>")
        if joint not in {j.name for j in self.models[inst].joints}:
            raise PbdError(f"unknown joint {key!r}: object {inst!r} has no joint {joint!r}")
        return inst, joint

    def instance_of(self, frame_id: str) -> str | None:
        """The instance a frame belongs to (``None`` for ``world``)."""
        if frame_id == WORLD:
            return None
        if frame_id not in self._index:
            raise PbdError(f"unknown frame {frame_id!r}")
        return self._index[frame_id][0]

    def world_poses(
        self,
        frame_id: str,
        object_poses: Mapping[str, ArrayLike] | None = None,
        joint_values: Mapping[str, ArrayLike] | None = None,
    ) -> NDArray[np.float64]:
        """World poses of one frame for ``n`` states.

        Parameters
        ----------
        frame_id : str
            ``world``, ``<instance>`` or ``<instance>/<frame>``.
        object_poses : Mapping[str, array_like], optional
            Instance to world poses, shape ``(n, 4, 4)`` or ``(4, 4)``; missing instances use the
            defaults given at construction.
        joint_values : Mapping[str, array_like], optional
            ``<instance>/<joint>`` to values, shape ``(n,)`` or scalar (radians or metres).

        Returns
        -------
        T_world_frame : ndarray, shape (n, 4, 4)
            ``n`` is the largest leading size of the inputs used (1 if all are single poses).

        Raises
        ------
        PbdError
            For an unknown frame or joint, or an instance without any pose.
        """
        object_poses = object_poses or {}
        joint_values = joint_values or {}
        if frame_id == WORLD:
            n = max((np.shape(v)[0] for v in object_poses.values() if np.ndim(v) == 3), default=1)
            return np.broadcast_to(np.eye(4), (n, 4, 4)).copy()
        if frame_id not in self._index:
            raise PbdError(f"unknown frame {frame_id!r}")
        inst, _, link, T_link_frame = self._index[frame_id]
        if inst in object_poses:
            T_w_o = np.asarray(object_poses[inst], dtype=np.float64)
        elif inst in self.default_poses:
            T_w_o = self.default_poses[inst]
        else:
            raise PbdError(f"no pose for instance {inst!r} (needed by frame {frame_id!r})")
        if T_w_o.shape[-2:] != (4, 4) or T_w_o.ndim not in (2, 3):
            raise ValueError(
                f"pose of {inst!r} must have shape (n, 4, 4) or (4, 4), got {T_w_o.shape}"
            )
        T_w_o = T_w_o.reshape(-1, 4, 4)
        if link is None:
            return T_w_o.copy()
        model = self.models[inst]
        q: dict[str, NDArray[np.float64]] = {}
        for j in model.joints:
            key = f"{inst}/{j.name}"
            if key in joint_values:
                q[j.name] = np.atleast_1d(np.asarray(joint_values[key], dtype=np.float64))
            elif key in self.default_joints:
                q[j.name] = np.atleast_1d(np.float64(self.default_joints[key]))
        for key in joint_values:
            if key.partition("/")[0] == inst:
                self._split_joint(key)
        n = max([T_w_o.shape[0], *(v.shape[0] for v in q.values())])
        for name, v in q.items():
            if v.shape[0] not in (1, n):
                raise ValueError(f"joint {inst}/{name} has {v.shape[0]} values, expected 1 or {n}")
        T_o_l = model.link_transforms(q, n)[link]
        return np.broadcast_to(T_w_o, (n, 4, 4)) @ T_o_l @ T_link_frame
