"""dataset.json and meta.json through their models: versions, migration, refusal, errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hand_made import WORLD, meta

from vrdemo.dataset import (
    SCHEMA_VERSION,
    DatasetError,
    Disc,
    EpisodeMeta,
    dump,
    read_info,
    read_meta,
    world_digest,
)


def write(path: Path, data: object) -> Path:
    path.write_text(data if isinstance(data, str) else json.dumps(data, indent=2))
    return path


def test_schema_3_reads_as_written(tmp_path: Path) -> None:
    path = write(tmp_path / "meta.json", meta("pancake", "000003"))
    read = read_meta(path)
    assert read.schema_version == SCHEMA_VERSION == 3
    assert read.demonstrator.kind == "scripted" and read.demonstrator.task == "pancake"
    assert read.world == WORLD and read.world_sha256 == world_digest(WORLD)
    assert read.surfaces["cup"] == Disc(shape="disc", centre=(0.0, 0.0, 0.05), radius=0.04)
    assert read.particle_groups["batter"].cls == "knowrob:LiquidTangibleThing"
    assert read.success is True


def test_schema_2_is_read_through_the_migration(tmp_path: Path) -> None:
    path = write(tmp_path / "meta.json", meta("pizza", "000001", version=2))
    read = read_meta(path, dataset_version=2)
    assert read.schema_version == 3
    assert read.demonstrator.model_dump(exclude_none=True) == {"kind": "scripted", "task": "pizza"}
    assert read.world is None and read.world_sha256 is None


@pytest.mark.parametrize("version", [1, 4, "3", None])
def test_other_versions_are_refused_with_file_found_and_expected(
    tmp_path: Path, version: object
) -> None:
    path = write(tmp_path / "meta.json", meta("pancake", "000000", schema_version=version))
    with pytest.raises(DatasetError) as caught:
        read_meta(path)
    text = str(caught.value)
    assert text.startswith(f"{path}: schema_version: {version!r}, but this vrdemo reads schema 3")
    assert "(and 2 through a migration)" in text


def test_a_dataset_json_of_schema_1_is_refused(tmp_path: Path) -> None:
    info = {"name": "old", "schema_version": 1, "vrdemo_version": "0.0.1", "scenarios": []}
    path = write(tmp_path / "dataset.json", info)
    with pytest.raises(DatasetError, match=r"dataset.json: schema_version: 1, but this vrdemo"):
        read_info(path)


def test_a_meta_without_version_in_a_schema_3_dataset_is_an_error(tmp_path: Path) -> None:
    data = meta("pancake", "000000")
    del data["schema_version"]
    path = write(tmp_path / "meta.json", data)
    with pytest.raises(DatasetError, match=r"meta\.json: schema_version: missing"):
        read_meta(path, dataset_version=3)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[]", "not a JSON object (found list)"),
        (
            '{"name": "x",',
            "not valid JSON (Expecting property name enclosed in double quotes at "
            "line 1 column 14)",
        ),
        ('{"name": "x", "schema_version": 3, "vrdemo_version": "0.1.0"}', "scenarios: missing"),
        ('{"name": "x", "vrdemo_version": "0.1.0", "scenarios": []}', "schema_version: missing"),
        (
            '{"name": "x", "schema_version": 3, "vrdemo_version": "0.1.0", "scenarios": "pan"}',
            "scenarios: input should be a valid list",
        ),
    ],
)
def test_bad_dataset_json_names_the_file_and_field(tmp_path: Path, text: str, message: str) -> None:
    path = write(tmp_path / "dataset.json", text)
    with pytest.raises(DatasetError) as caught:
        read_info(path)
    assert str(caught.value).startswith(f"{path}: {message}")


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"surfaces": {"cup": {"shape": "disc", "centre": [0, 0, 0]}}},
            "surfaces.cup.radius: missing",
        ),
        ({"surfaces": {"cup": {"shape": "star"}}}, "surfaces.cup: unknown kind 'star'"),
        (
            {"surfaces": {"cup": {"shape": "rectangle", "centre": [0, 0], "half_size": [1, 1]}}},
            "surfaces.cup.centre",
        ),
        ({"outcome": {"roundness": 1.0}}, "outcome.success: missing or not true/false"),
        ({"demonstrator": {"kind": "robot"}}, "demonstrator.kind: is 'robot', expected"),
        ({"demonstrator": {"kind": "scripted"}}, "demonstrator: task: a scripted demonstrator"),
        ({"physics": {"dt": 0.01}}, "physics.log_every_steps: missing"),
        ({"world_sha256": None}, "world_sha256: given without world"),
        ({"sim_seconds": 1.5}, "sim_seconds: is 1.5, which is not step 100 (steps) of physics.dt"),
        ({"sim_seconds": float("inf")}, "sim_seconds: is inf, which is not step 100"),
        ({"iri": 3}, "iri: input should be a valid string"),
    ],
)
def test_bad_meta_names_the_file_and_field(tmp_path: Path, change: dict, message: str) -> None:
    path = write(tmp_path / "meta.json", meta("pancake", "000000", **change))
    with pytest.raises(DatasetError) as caught:
        read_meta(path)
    assert str(caught.value).startswith(f"{path}: {message}"), str(caught.value)


def test_dump_keeps_order_numbers_and_unknown_fields() -> None:
    data = meta("pancake", "000000", later_field={"kept": 1})
    text = dump(EpisodeMeta.model_validate(data))
    assert text == json.dumps(data, indent=2) + "\n"  # ints stay ints, floats floats
    assert '"passes": 3\n' in text and '"numSolverIterations": 10,' in text


def test_dump_leaves_out_what_is_unknown() -> None:
    data = meta("pancake", "000000")
    del data["world"], data["world_sha256"]
    text = dump(EpisodeMeta.model_validate(data))
    assert '"world' not in text and '"device"' not in text
