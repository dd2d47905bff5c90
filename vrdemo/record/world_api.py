"""What the recorder needs of a world and a demonstrator (docs/architecture.md, docs/worlds.md).

The recorder is written against these protocols rather than the concrete classes of
`vrdemo.sim`, so that tests can drive it with small scenes whose physics they control.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol

import numpy as np

from vrdemo.sim.surface import TopFace


class ModelLike(Protocol):
    name: str
    body_id: int
    cls: str
    links: Mapping[str, int]
    fixed: bool  # mass 0: never moves


class ParticleGroupLike(Protocol):
    name: str
    cls: str
    body_ids: list[int]
    radius: float
    container: str | None

    def poses(self) -> tuple[np.ndarray, np.ndarray]: ...

    def pose_rows(self) -> np.ndarray:
        """(N, 7) float64: x y z qx qy qz qw of each particle, in particle id order."""
        ...


class HandLike(Protocol):
    model: str
    finger_links: tuple[int, int]
    holding: str | None

    @property
    def target(self) -> tuple[Sequence[float], Sequence[float], float]:
        """The last commanded (position, orientation xyzw, grip 0..1): the logged action."""
        ...


class WorldLike(Protocol):
    # Read-only members, so that a world's own (invariant) dict types satisfy them.
    @property
    def client(self) -> int: ...

    @property
    def dt(self) -> float: ...

    @property
    def step_index(self) -> int: ...

    @property
    def models(self) -> Mapping[str, Any]: ...

    @property
    def particle_groups(self) -> Mapping[str, Any]: ...

    @property
    def hand(self) -> Any: ...

    @property
    def time(self) -> float: ...

    def step(self) -> None: ...

    def owner_of(self, body_id: int) -> str: ...

    def particle_positions(self, group: str) -> np.ndarray: ...

    def top_faces(self) -> Mapping[str, TopFace]:
        """The face each object's particles lie *on* (meta.json `surfaces`; may be empty)."""
        ...

    def snapshot(self) -> Mapping[str, Any] | None:
        """The resolved world file (meta.json `world`), or None for a scene built otherwise."""
        ...

    def close(self) -> None: ...


class DemonstratorLike(Protocol):
    @property
    def instruction(self) -> str: ...

    @property
    def params(self) -> Mapping[str, float]: ...

    @property
    def max_steps(self) -> int: ...

    def act(self) -> bool: ...
