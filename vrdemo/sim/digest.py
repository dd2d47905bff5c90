"""A digest of a PyBullet world's whole dynamic state, to compare two runs step for step.

The frames an episode logs are float32 and every few steps; two runs can differ in the last
bits of a float64 for hundreds of steps before a logged value shows it (data/sample's episode
000000 did from step 217 on, and its frames only from step 432: docs/reproducibility.md). The
digest covers every body's base pose and velocity and every joint's position and velocity, as
the float64 bits PyBullet reports, in body and joint order.
"""

from __future__ import annotations

import hashlib
import struct

from vrdemo.sim.bullet import pb


def state_values(client: int) -> list[float]:
    """Every body's position, orientation, linear and angular velocity, then its joints'
    positions and velocities, in PyBullet's body order."""
    values: list[float] = []
    for index in range(pb.getNumBodies(physicsClientId=client)):
        body = pb.getBodyUniqueId(index, physicsClientId=client)
        position, orientation = pb.getBasePositionAndOrientation(body, physicsClientId=client)
        linear, angular = pb.getBaseVelocity(body, physicsClientId=client)
        values += (*position, *orientation, *linear, *angular)
        for joint in range(pb.getNumJoints(body, physicsClientId=client)):
            state = pb.getJointState(body, joint, physicsClientId=client)
            values += (state[0], state[1])
    return values


def state_digest(client: int) -> str:
    """16 hex digits of SHA-256 over `state_values` (equal digests: the same float64 bits)."""
    values = state_values(client)
    return hashlib.sha256(struct.pack(f"<{len(values)}d", *values)).hexdigest()[:16]
