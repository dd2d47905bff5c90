"""World files a hostile but fair user writes: every number finite and in a range that keeps
the world buildable, names fit for IRIs, and files that are not UTF-8, nested too deeply or
expanding without end; each a WorldFileError naming the file and the field."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
import yaml

from vrdemo.sim import WorldFileError, load_world_spec
from vrdemo.sim.spec import MAX_FILE_NODES, MAX_PARTICLES

WORLD = (Path(__file__).resolve().parents[2] / "worlds" / "pancake.yaml").read_text()


def refused(tmp_path: Path, text: str | bytes) -> str:
    path = tmp_path / "world.yaml"
    path.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(WorldFileError) as caught:
        load_world_spec(path)
    assert str(caught.value).startswith(f"{path}: ")
    return str(caught.value).removeprefix(f"{path}: ")


def edited(old: str, new: str) -> str:
    assert WORLD.count(old) >= 1, old
    return WORLD.replace(old, new, 1)


@pytest.mark.parametrize(
    "old, new, message",
    [
        ("count: 250", "count: 10000000", f"particles.batter.count: must be <= {MAX_PARTICLES}"),
        ("mass: 0.15", "mass: .inf", "objects.batter_bottle.mass: must be a finite number"),
        ("mass: 0.15", "mass: .nan", "objects.batter_bottle.mass: must be a finite number"),
        ("mass: 0.15", "mass: 1.0e9", "objects.batter_bottle.mass: must be <= 1000"),
        ("mass: 0.15", "mass: 2001-12-14", "objects.batter_bottle.mass: must be a number, not"),
        ("radius: 0.005", "radius: -0.5", "particles.batter.radius: must be > 0"),
        ("radius: 0.005", "radius: 1.0e300", "particles.batter.radius: must be <= 10"),
        ("mass: 0.0008", "mass: .inf", "particles.batter.mass: must be a finite number"),
        ("count: 250", "count: 2.5", "particles.batter.count: must be a whole number, not 2.5"),
    ],
)
def test_numbers_out_of_range_name_the_field(tmp_path, old: str, new: str, message: str) -> None:
    assert refused(tmp_path, edited(old, new)).startswith(message)


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("physics.dt", 1.0, "must be <= 0.1"),
        ("physics.solver_iterations", 10**10, "must be <= 1000"),
        ("physics.gravity", -1.0e6, "must be >= -100"),
        ("hand.drive_force", math.inf, "must be a finite number"),
        ("hand.start", [0.0, 0.3, 1.0e12], "must be <= 10"),
        ("table.size", [0.9, math.nan, 0.75], "must be a finite number"),
        ("objects.spatula.placement.x", [-math.inf, 0.1], "must be a finite number"),
        ("objects.spatula.friction", 1.0e9, "must be <= 100"),
        ("objects.spatula.color", [0.5, 0.5, 2.0, 1.0], "must be <= 1"),
        ("assists.grasp.release_after_steps", 10**12, "must be <= 100000"),
    ],
)
def test_every_kind_of_number_is_bounded(tmp_path, field: str, value: object, message: str) -> None:
    data = yaml.safe_load(WORLD)
    *path, last = field.split(".")
    node = data
    for key in path:
        node = node.setdefault(key, {})
    node[last] = value
    named = refused(tmp_path, yaml.safe_dump(data))
    assert named.startswith(field) and named.endswith(message), named


def test_all_groups_together_are_bounded(tmp_path: Path) -> None:
    text = edited("count: 250", f"count: {MAX_PARTICLES}")
    text = text.replace("particles:\n", "particles:\n  crumbs:\n    class: knowrob:Crumb\n"
                        "    count: 1\n    radius: 0.005\n    mass: 0.001\n", 1)  # fmt: skip
    assert refused(tmp_path, text) == f"particles: {MAX_PARTICLES + 1} in all, more than 10000"


def test_names_become_iris_so_they_must_be_names(tmp_path: Path) -> None:
    message = refused(tmp_path, edited("  spatula:\n", "  'spa tula>':\n"))
    assert message.startswith("objects.spa tula>: not a name")


def test_a_file_that_is_not_utf8_names_the_line(tmp_path: Path) -> None:
    latin1 = WORLD.encode() + "# crêpe\n".encode("latin-1")
    line = WORLD.count("\n") + 1
    assert refused(tmp_path, latin1) == f"line {line}: not UTF-8 text (byte 0xea)"
    assert refused(tmp_path, b"\xff\xfe") == "line 1: not UTF-8 text (byte 0xff)"


def test_deep_nesting_is_refused_not_a_recursion_error(tmp_path: Path) -> None:
    lists = "objects: " + "[" * 100_000 + "]" * 100_000
    maps = WORLD + "\nextra: " + "{b: " * 5_000 + "1" + "}" * 5_000
    assert refused(tmp_path, lists) == "nested too deeply to be a world file"
    assert refused(tmp_path, maps) == "nested too deeply to be a world file"


def test_aliases_that_expand_without_end_are_refused(tmp_path: Path) -> None:
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 8)]
    assert refused(tmp_path, "\n".join(lines)).startswith(f"more than {MAX_FILE_NODES} values")


def test_an_integer_python_will_not_read_is_invalid_yaml(tmp_path: Path) -> None:
    message = refused(tmp_path, edited("count: 250", "count: " + "9" * 5_000))
    assert message.startswith("not valid YAML: Exceeds the limit")


def test_the_shipped_worlds_are_within_the_limits() -> None:
    for name in ("pancake", "pizza"):
        load_world_spec(Path(__file__).resolve().parents[2] / "worlds" / f"{name}.yaml")
