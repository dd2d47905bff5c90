"""Opening a dataset, and the one resolver of episode names."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hand_made import WORLD, meta, write_dataset

from vrdemo.dataset import Dataset, DatasetError, EpisodeNameError, Layout


def test_open_checks_each_meta_version_and_reads_the_rest_on_first_use(
    two_scenarios: Layout,
) -> None:
    path = two_scenarios.episode_dir("pizza", "000001") / "meta.json"
    path.write_text(json.dumps(meta("pizza", "000001", steps=-1), indent=2))
    dataset = Dataset.open(two_scenarios.root)
    assert next(iter(dataset.episodes)) == "http://vrdemo.org/kb/log#pancake_000000"
    assert dataset.scenarios == ["pancake", "pizza"]
    bad = dataset.episode("pizza_000001")
    with pytest.raises(DatasetError, match=r"meta\.json: steps: input should be greater"):
        bad.meta  # noqa: B018 (read on first use)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{\n  "schema_version": 4,\n  "iri": "x"}', "schema_version: 4, but this vrdemo reads"),
        ('{"iri": "x", "schema_version": 4}', "schema_version: 4, but this vrdemo reads"),
        ("not json", "not valid JSON"),
        ('{"iri": "x"}', "schema_version: missing"),
    ],
)
def test_open_refuses_a_meta_of_another_version(
    two_scenarios: Layout, text: str, message: str
) -> None:
    path = two_scenarios.episode_dir("pizza", "000001") / "meta.json"
    path.write_text(text)
    with pytest.raises(DatasetError) as caught:
        Dataset.open(two_scenarios.root)
    assert str(caught.value).startswith(f"{path}: {message}")


@pytest.mark.parametrize(
    "name",
    [
        "pancake_000003",
        "vrlog:pancake_000003",
        "http://vrdemo.org/kb/log#pancake_000003",
        "<http://vrdemo.org/kb/log#pancake_000003>",
        "000003",
        "3",
        " pancake_000003 ",
    ],
)
def test_every_name_of_an_episode(two_scenarios: Layout, name: str) -> None:
    episode = Dataset.open(two_scenarios.root).episode(name)
    assert (episode.scenario, episode.id, episode.name) == ("pancake", "000003", "pancake_000003")


def test_an_id_of_several_scenarios_needs_the_scenario(two_scenarios: Layout) -> None:
    dataset = Dataset.open(two_scenarios.root)
    with pytest.raises(EpisodeNameError, match=r"several scenarios \(pancake, pizza\)"):
        dataset.episode("000001")
    assert dataset.episode("000001", "pizza").name == "pizza_000001"
    assert dataset.episode("1", scenario="pancake").name == "pancake_000001"


def test_unknown_names_list_close_matches(two_scenarios: Layout) -> None:
    dataset = Dataset.open(two_scenarios.root)
    with pytest.raises(EpisodeNameError) as caught:
        dataset.episode("pancake_00003")
    assert str(caught.value).startswith(f"{two_scenarios.root}: no episode pancake_00003 (6 ")
    assert "close matches: pancake_000003" in str(caught.value)
    with pytest.raises(EpisodeNameError, match="it is an episode of scenario pancake"):
        dataset.episode("pancake_000003", scenario="pizza")
    with pytest.raises(
        EpisodeNameError, match=r"no scenario 'salad' \(the dataset has pancake, pizza"
    ):
        dataset.episode("000000", scenario="salad")


def test_select_in_dataset_order(two_scenarios: Layout) -> None:
    dataset = Dataset.open(two_scenarios.root)
    assert [e.name for e in dataset.select("pizza")] == ["pizza_000000", "pizza_000001"]
    chosen = dataset.select(names=["vrlog:pizza_000001", "pancake_000002", "pizza_000001"])
    assert [e.name for e in chosen] == ["pancake_000002", "pizza_000001"]


def test_a_folder_that_is_not_a_dataset(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match="no such dataset folder"):
        Dataset.open(tmp_path / "nowhere")
    (tmp_path / "file").write_text("")
    with pytest.raises(DatasetError, match="file: not a folder"):
        Dataset.open(tmp_path / "file")
    with pytest.raises(DatasetError, match="not a vrdemo dataset"):
        Dataset.open(tmp_path)
    (tmp_path / "scenario=pancake").mkdir()
    with pytest.raises(DatasetError, match=r"dataset.json: missing \(every dataset has one\)"):
        Dataset.open(tmp_path)


def test_a_scenario_folder_dataset_json_does_not_list(two_scenarios: Layout) -> None:
    info = json.loads(two_scenarios.info_path.read_text())
    two_scenarios.info_path.write_text(json.dumps(info | {"scenarios": ["pancake"]}))
    with pytest.raises(DatasetError, match="scenarios: does not list 'pizza', which has a folder"):
        Dataset.open(two_scenarios.root)


def test_meta_must_name_its_own_folder(two_scenarios: Layout) -> None:
    path = two_scenarios.episode_dir("pancake", "000001") / "meta.json"
    path.write_text(json.dumps(meta("pancake", "000002")))
    episode = Dataset.open(two_scenarios.root).episode("pancake_000001")
    with pytest.raises(DatasetError, match=r"iri: 'http://vrdemo\.org/kb/log#pancake_000002', but"):
        episode.meta  # noqa: B018


def test_a_schema_2_dataset_reads_its_metas_through_the_migration(tmp_path: Path) -> None:
    layout = write_dataset(tmp_path / "old", [("pancake", "000000")], version=2)
    episode = Dataset.open(layout.root).episode("pancake_000000")
    assert episode.dataset_version == 2 and episode.meta.world is None
    assert episode.meta.demonstrator.task == "pancake"


def test_the_world_snapshot_is_checked_against_its_hash(two_scenarios: Layout) -> None:
    path = two_scenarios.episode_dir("pancake", "000002") / "meta.json"
    path.write_text(json.dumps(meta("pancake", "000002", world_sha256="0" * 64)))
    dataset = Dataset.open(two_scenarios.root)
    assert dataset.episode("pancake_000001").world == WORLD
    episode = dataset.episode("pancake_000002")
    assert episode.meta.world == WORLD  # read; the hash is checked where the world is used
    with pytest.raises(DatasetError, match=r"world_sha256: does not match the world snapshot"):
        episode.world  # noqa: B018
