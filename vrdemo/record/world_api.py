"""What the recorder needs of a world and a demonstrator (/work/notes/sim-record-contract.md).

The recorder is written against these protocols rather than the concrete classes of
`vrdemo.sim`, so that tests can drive it with small scenes whose physics they control.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

import numpy as np


class ModelLike(Protocol):
    name: str
    body_id: int
    cls: str
    links: Mapping[str, int]


class ParticleGroupLike(Protocol):
    name: str
    cls: str
    body_ids: list[int]
    radius: float
    container: str | None


class HandLike(Protocol):
    model: str
    finger_links: tuple[int, int]
    holding: str | None


class WorldLike(Protocol):
    client: int
    dt: float
    step_index: int
    models: Mapping[str, Any]
    particle_groups: Mapping[str, Any]
    hand: Any

    @property
    def time(self) -> float: ...

    def step(self) -> None: ...

    def owner_of(self, body_id: int) -> str: ...

    def particle_positions(self, group: str) -> np.ndarray: ...

    def close(self) -> None: ...


class DemonstratorLike(Protocol):
    instruction: str
    params: Mapping[str, float]
    max_steps: int

    def act(self) -> bool: ...
