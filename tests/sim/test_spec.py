"""World files: the shipped ones load; mistakes name the file and the field."""

from pathlib import Path

import pytest
import yaml

from vrdemo.sim import WorldFileError, load_world_spec

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


@pytest.mark.parametrize("name", ["pancake"])
def test_shipped_worlds_load(name: str) -> None:
    spec = load_world_spec(WORLDS / f"{name}.yaml")
    assert spec.name == name
    assert all(":" in obj.cls for obj in spec.objects.values())


def _broken(tmp_path: Path, edit: dict[str, object]) -> Path:
    data = yaml.safe_load((WORLDS / "pancake.yaml").read_text())
    for dotted, value in edit.items():
        *head, last = dotted.split(".")
        node = data
        for key in head:
            node = node[key]
        if value is None:
            del node[last]
        else:
            node[last] = value
    path = tmp_path / "pancake.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({"objects.spatula.mass": 0}, "objects.spatula.mass: must be > 0"),
        ({"objects.spatula.class": "Spatula"}, "objects.spatula.class: must be a CURIE"),
        ({"objects.spatula.shape.type": "mesh"}, "objects.spatula.shape: unknown type 'mesh'"),
        ({"objects.spatula.colour": [1, 0, 0, 1]}, "objects.spatula.colour: unknown field"),
        ({"particles.batter.count": -3}, "particles.batter.count: must be > 0"),
        ({"particles.batter.container": "jug"}, "particles.batter.container: no object 'jug'"),
        ({"objects.spatula.placement.x": [0.2, -0.2]}, "objects.spatula.placement.x: range"),
        ({"hand.start": None}, "hand.start: required"),
        ({"assists.pancake.tool_part": "tip"}, "assists.pancake.tool_part: no part 'tip'"),
    ],
)
def test_errors_name_file_and_field(tmp_path: Path, edit: dict[str, object], message: str) -> None:
    path = _broken(tmp_path, edit)
    with pytest.raises(WorldFileError) as caught:
        load_world_spec(path)
    assert str(caught.value).startswith(f"{path}: {message}")


def test_exact_message_for_a_bad_mass(tmp_path: Path) -> None:
    path = _broken(tmp_path, {"objects.spatula.mass": -1})
    with pytest.raises(WorldFileError) as caught:
        load_world_spec(path)
    assert str(caught.value) == f"{path}: objects.spatula.mass: must be > 0"
    assert caught.value.field == "objects.spatula.mass"


def test_missing_file_and_bad_yaml(tmp_path: Path) -> None:
    with pytest.raises(WorldFileError, match="cannot read"):
        load_world_spec(tmp_path / "nope.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("objects: [1, 2\n")
    with pytest.raises(WorldFileError, match="not valid YAML"):
        load_world_spec(bad)
