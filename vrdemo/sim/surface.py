"""The top face of an object: what particles lie *on* (the batter on the maker, the sauce on
the dough).

It is the level top of the object's first part (a world file names its parts in order; the
first is the one things rest on): a disc for a cylinder or a sphere, a rectangle for a box,
in the object's frame. Part rotations are ignored, as everywhere a part's top is taken.
The outcome measures "on the maker" on it, and the recorder writes it to meta.json
(`surfaces`) so that the knowledge base's `on(Group, Support)` takes the same face.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from vrdemo.sim.spec import Box, Compound, Cylinder, Sphere, shape_parts


@dataclass(frozen=True)
class TopFace:
    """A disc of `radius` or a rectangle of `half_size`, level at `centre` (object frame)."""

    centre: tuple[float, float, float]
    radius: float | None = None
    half_size: tuple[float, float] | None = None

    def covers(self, local: np.ndarray) -> np.ndarray:
        """Which (N, 3) object-frame points lie over the face (in the plane, at any height)."""
        dx, dy = local[:, 0] - self.centre[0], local[:, 1] - self.centre[1]
        if self.half_size is None:
            return np.sqrt(dx * dx + dy * dy) <= self.radius
        return (np.abs(dx) <= self.half_size[0]) & (np.abs(dy) <= self.half_size[1])

    def as_json(self) -> dict[str, Any]:
        centre = list(self.centre)
        if self.half_size is None:
            return {"shape": "disc", "centre": centre, "radius": self.radius}
        return {"shape": "rectangle", "centre": centre, "half_size": list(self.half_size)}


def top_face(shape: Box | Cylinder | Sphere | Compound) -> TopFace:
    part = next(iter(shape_parts(shape).values()))
    x, y, z = part.offset
    if isinstance(part, Box):
        return TopFace((x, y, z + part.size[2] / 2), half_size=(part.size[0] / 2, part.size[1] / 2))
    return TopFace((x, y, z + part.half_height()), radius=part.radius)
