"""PyBullet worlds: scene building from worlds/*.yaml, the hand, particles and the assists.

Imports nothing of the rest of the project.
"""

from vrdemo.sim.hand import Hand
from vrdemo.sim.particles import ParticleGroup
from vrdemo.sim.scene import Model
from vrdemo.sim.spec import WorldFileError, WorldSpec, load_world_spec
from vrdemo.sim.world import World

__all__ = [
    "Hand",
    "Model",
    "ParticleGroup",
    "World",
    "WorldFileError",
    "WorldSpec",
    "load_world_spec",
]
