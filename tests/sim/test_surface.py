"""The top face of an object's first part: what the outcome and on(Group, Support) measure on."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from vrdemo.sim.spec import Box, Compound, Cylinder, Sphere, load_world_spec
from vrdemo.sim.surface import TopFace, top_face

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def test_faces_of_each_primitive_and_of_a_compound() -> None:
    cylinder = Cylinder(type="cylinder", radius=0.13, length=0.04, offset=(0, 0, 0.02))
    assert top_face(cylinder) == TopFace((0, 0, 0.04), radius=0.13)
    box = Box(type="box", size=(0.2, 0.1, 0.02), offset=(0.1, 0, 0.01))
    assert top_face(box) == TopFace((0.1, 0, 0.02), half_size=(0.1, 0.05))
    assert top_face(Sphere(type="sphere", radius=0.05)) == TopFace((0, 0, 0.05), radius=0.05)
    # A compound's face is its first part's: the bowl's bottom, not its walls.
    bowl = Compound(
        type="compound",
        parts={"bottom": box, "wall": Box(type="box", size=(0.01, 0.1, 0.08), offset=(0, 0, 0.04))},
    )
    assert top_face(bowl) == top_face(box)


def test_covers_a_disc_and_a_rectangle_in_the_plane() -> None:
    points = np.array([[0.0, 0.0, 5.0], [0.09, 0.09, 0.0], [0.12, 0.0, 0.0], [0.0, 0.2, 0.0]])
    disc = TopFace((0, 0, 0), radius=0.125)
    assert disc.covers(points).tolist() == [True, False, True, False]
    square = TopFace((0, 0, 0), half_size=(0.125, 0.125))
    assert square.covers(points).tolist() == [True, True, True, False]


@pytest.mark.parametrize(
    ("world", "support"), [("pancake", "pancake_maker"), ("pizza", "pizza_dough")]
)
def test_the_shipped_supports_are_discs(world: str, support: str) -> None:
    spec = load_world_spec(WORLDS / f"{world}.yaml")
    face = top_face(spec.objects[support].shape).as_json()
    assert face["shape"] == "disc" and face["radius"] > 0.1
