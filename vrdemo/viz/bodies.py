"""Points of bodies over time: the bottle's opening, the spatula's blade, the spoon's head.

The raw data log each body's frame pose; the world the episode was recorded in (its meta.json
keeps it: vrdemo.recorded_world) says where on the body a point of interest sits (a
container's ``opening``, a tool's part). A :class:`BodyPoint` names such a point and the body
axis to draw with it; :func:`paths` reads the poses of many of them in one batched raw-store
query and moves the point and the axis into the world.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vrdemo.dataset import Episode
from vrdemo.kb import KnowledgeBase
from vrdemo.sim.spec import WorldSpec, shape_parts
from vrdemo.viz.errors import WorldMismatch

UP = (0.0, 0.0, 1.0)


@dataclass(frozen=True)
class BodyPoint:
    """A point fixed on a model's link (``offset`` in the link frame) and an axis of that frame."""

    model: str
    link: str = "base"
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = UP
    label: str = ""

    @property
    def name(self) -> str:
        return self.label or self.model


@dataclass(frozen=True)
class Path3:
    """A point's positions (K, 3) and the body axis's world direction (K, 3) at times t (K,)."""

    t: np.ndarray
    points: np.ndarray
    axes: np.ndarray

    def __len__(self) -> int:
        return len(self.t)


def rotate(quaternions: np.ndarray, vector: tuple[float, float, float]) -> np.ndarray:
    """``vector`` turned by each xyzw quaternion of a (K, 4) array: a (K, 3) array."""
    q = quaternions / np.linalg.norm(quaternions, axis=1, keepdims=True)
    xyz, w = q[:, :3], q[:, 3:4]
    v = np.asarray(vector, dtype=np.float64)
    t = 2.0 * np.cross(xyz, v)
    return v + w * t + np.cross(xyz, t)


def paths(
    kb: KnowledgeBase, requests: list[tuple[Episode, BodyPoint, float, float]]
) -> list[Path3]:
    """For each (episode, point, start, end): the point's path over [start, end] (one query)."""
    reads = kb.raw().trajectories(
        [(e, p.model, p.link, start, end) for e, p, start, end in requests]
    )
    result = []
    for (_, point, _, _), rows in zip(requests, reads, strict=True):
        quaternions = rows[:, 4:8]
        if not len(rows):
            empty = np.empty((0, 3))
            result.append(Path3(rows[:, 0], empty, empty))
            continue
        result.append(
            Path3(
                rows[:, 0],
                rows[:, 1:4] + rotate(quaternions, point.offset),
                rotate(quaternions, point.axis),
            )
        )
    return result


def model_of_class(spec: WorldSpec, cls: str) -> str:
    """The one object of the world whose class is ``cls`` (a CURIE)."""
    names = [n for n, o in spec.objects.items() if o.cls == cls]
    if len(names) != 1:
        raise WorldMismatch(f"world {spec.name}: {len(names)} objects of class {cls}, expected one")
    return names[0]


def group_of_class(spec: WorldSpec, cls: str) -> str:
    names = [n for n, g in spec.particles.items() if g.cls == cls]
    if len(names) != 1:
        raise WorldMismatch(f"world {spec.name}: {len(names)} particle groups of class {cls}")
    return names[0]


def opening(spec: WorldSpec, container: str) -> BodyPoint:
    """A container's opening, with the container's up axis (pointing out of the opening)."""
    where = spec.objects[container].opening
    if where is None:
        raise WorldMismatch(f"world {spec.name}: objects.{container} has no opening")
    return BodyPoint(container, offset=where, label=f"{container} opening")


def tool_part(spec: WorldSpec, tool: str, part: str) -> BodyPoint:
    """The centre of a part of a tool (the spatula's blade), with the tool's up axis (the
    part's normal for a flat part)."""
    parts = shape_parts(spec.objects[tool].shape)
    if part not in parts:
        raise WorldMismatch(f"world {spec.name}: objects.{tool} has no part {part!r}")
    return BodyPoint(tool, offset=parts[part].offset, label=f"{tool} {part}")
