"""Pose frames: the state of a world at one step as one compact binary websocket message.

A frame is little-endian: a 24-byte header, then float32 values, so that the page reads them
with one `Float32Array` over the message (no JSON per particle):

| bytes | type | what |
|---|---|---|
| 0-3 | ASCII | `VRPF` (a pose frame; other binary kinds may come) |
| 4-7 | uint32 | step |
| 8-15 | float64 | simulated time, seconds |
| 16-19 | uint32 | L, links (the scene's `bodies`, in their order) |
| 20-23 | uint32 | P, particles (all groups, in the scene's order, by particle id) |
| 24- | float32 | L x 7: x y z qx qy qz qw of each link frame |
| then | float32 | P x 3: x y z of each particle |

`live_frame` reads a vrdemo.sim World in the order of vrdemo.web.scene.body_layout; a
recorded step gives the same arrays from frames.parquet (its rows' first seven values, in file
order) and particles.parquet.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from vrdemo.web.scene import BodyRef

if TYPE_CHECKING:
    from vrdemo.sim.world import World

MAGIC = b"VRPF"
_HEADER = struct.Struct("<4sIdII")
HEADER_BYTES = _HEADER.size  # 24: the floats start 4-byte aligned


@dataclass(frozen=True)
class PoseFrame:
    step: int
    t: float
    links: np.ndarray  # (L, 7)
    particles: np.ndarray  # (P, 3)


def pack_frame(step: int, t: float, links: np.ndarray, particles: np.ndarray) -> bytes:
    """One binary message of link poses (L, 7) and particle positions (P, 3)."""
    links32 = np.ascontiguousarray(links, dtype="<f4").reshape(-1, 7)
    particles32 = np.ascontiguousarray(particles, dtype="<f4").reshape(-1, 3)
    header = _HEADER.pack(MAGIC, step, t, len(links32), len(particles32))
    return header + links32.tobytes() + particles32.tobytes()


def unpack_frame(message: bytes) -> PoseFrame:
    """The inverse of `pack_frame` (for tests and Python clients); raises ValueError."""
    if len(message) < HEADER_BYTES:
        raise ValueError(f"a pose frame has at least {HEADER_BYTES} bytes, not {len(message)}")
    magic, step, t, n_links, n_particles = _HEADER.unpack_from(message)
    if magic != MAGIC:
        raise ValueError(f"not a pose frame (starts {magic!r})")
    expected = HEADER_BYTES + 4 * (7 * n_links + 3 * n_particles)
    if len(message) != expected:
        raise ValueError(
            f"a pose frame of {n_links} links and {n_particles} particles has "
            f"{expected} bytes, not {len(message)}"
        )
    values = np.frombuffer(message, dtype="<f4", offset=HEADER_BYTES)
    links = values[: 7 * n_links].reshape(-1, 7)
    particles = values[7 * n_links :].reshape(-1, 3)
    return PoseFrame(step, t, links, particles)


def live_frame(world: World, layout: list[BodyRef]) -> bytes:
    """The world's current state as a pose frame, links in `layout` order."""
    from vrdemo.sim.bullet import pb

    links = np.empty((len(layout), 7), dtype=np.float64)
    client = world.client
    for i, ref in enumerate(layout):
        model = world.models[ref.model]
        index = model.links[ref.link]
        if index < 0:
            position, orientation = pb.getBasePositionAndOrientation(model.body_id, client)
        else:
            state = pb.getLinkState(model.body_id, index, physicsClientId=client)
            position, orientation = state[4], state[5]
        links[i, :3] = position
        links[i, 3:] = orientation
    groups = [world.particle_groups[name] for name in sorted(world.particle_groups)]
    particles = np.concatenate([g.poses()[0] for g in groups]) if groups else np.empty((0, 3))
    return pack_frame(world.step_index, world.time, links, particles)
