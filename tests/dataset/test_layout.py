"""The layout's one rule for what an episode folder is, and its checks of each folder's files."""

from __future__ import annotations

from pathlib import Path

import pytest
from hand_made import write_dataset

from vrdemo.dataset import DatasetError, Layout
from vrdemo.dataset.atomic import temp_name
from vrdemo.dataset.layout import EVENTS_FILE, partition_value


def test_episodes_in_scenario_then_id_order(two_scenarios: Layout) -> None:
    found = [(f.scenario, f.id) for f in two_scenarios.episode_folders()]
    assert found == [("pancake", f"{i:06d}") for i in range(4)] + [
        ("pizza", "000000"),
        ("pizza", "000001"),
    ]


def test_paths(tmp_path: Path) -> None:
    layout = Layout(tmp_path)
    assert layout.info_path == tmp_path / "dataset.json"
    assert layout.episode_dir("pancake", "000003") == tmp_path / "scenario=pancake/episode=000003"
    assert layout.file_glob("frames.parquet") == str(
        tmp_path / "scenario=*/episode=*/frames.parquet"
    )


@pytest.mark.parametrize(
    ("name", "value"),
    [
        ("episode=000003", "000003"),
        ("episode=a-b_c", "a-b_c"),
        ("episode=", None),
        ("episode=1.bak", None),
        ("episode=a b", None),
        ("scenario=x", None),
        ("episode", None),
    ],
)
def test_partition_values(name: str, value: str | None) -> None:
    assert partition_value("episode", name) == value


def test_hidden_entries_are_not_episodes(two_scenarios: Layout) -> None:
    scenario = two_scenarios.scenario_dir("pancake")
    (scenario / temp_name("episode=000009")).mkdir()  # a recording in flight
    (scenario / ".DS_Store").write_bytes(b"")
    (two_scenarios.episode_dir("pancake", "000000") / ".notes").write_text("hidden")
    assert len(two_scenarios.episode_folders()) == 6


@pytest.mark.parametrize("stray", ["episode=000003.bak", "notes.txt", "episode=7 copy"])
def test_a_stray_entry_in_a_scenario_folder_is_an_error(two_scenarios: Layout, stray: str) -> None:
    path = two_scenarios.scenario_dir("pizza") / stray
    path.mkdir() if stray.startswith("episode=") else path.write_text("x")
    with pytest.raises(DatasetError, match="not an episode folder") as caught:
        two_scenarios.episode_folders()
    assert caught.value.path == path


def test_a_missing_file_is_named(two_scenarios: Layout) -> None:
    missing = two_scenarios.episode_dir("pizza", "000001") / "actions.parquet"
    missing.unlink()
    with pytest.raises(DatasetError, match="missing") as caught:
        two_scenarios.episode_folders()
    assert caught.value.path == missing


def test_an_extra_file_is_named(two_scenarios: Layout) -> None:
    extra = two_scenarios.episode_dir("pancake", "000002") / "frames.parquet.old"
    extra.write_bytes(b"")
    with pytest.raises(DatasetError, match="not an episode file") as caught:
        two_scenarios.episode_folders()
    assert caught.value.path == extra
    assert str(caught.value).startswith(str(extra) + ": not an episode file (an episode holds ")


def test_a_reader_of_event_graphs_needs_events_ttl_only(tmp_path: Path) -> None:
    layout = write_dataset(tmp_path, [("pancake", "000000")])
    folder = layout.episode_dir("pancake", "000000")
    (folder / "frames.parquet").unlink()
    assert [f.id for f in layout.episode_folders((EVENTS_FILE,))] == ["000000"]
    (folder / "events.ttl").unlink()
    with pytest.raises(DatasetError, match=r"events\.ttl: missing"):
        layout.episode_folders((EVENTS_FILE,))


def test_an_episode_that_is_a_file_is_an_error(two_scenarios: Layout) -> None:
    (two_scenarios.scenario_dir("pizza") / "episode=000005").write_text("")
    with pytest.raises(DatasetError, match="not an episode folder"):
        two_scenarios.episode_folders()


@pytest.mark.parametrize("name", ["scenario=pan.cake", "scenario="])
def test_a_malformed_scenario_folder_is_an_error(two_scenarios: Layout, name: str) -> None:
    (two_scenarios.root / name).mkdir()
    with pytest.raises(DatasetError, match="not a scenario folder") as caught:
        two_scenarios.episode_folders()
    assert caught.value.path == two_scenarios.root / name


def test_other_entries_beside_the_scenarios_are_allowed(two_scenarios: Layout) -> None:
    (two_scenarios.root / "ontology.ttl").write_text("")
    (two_scenarios.root / "notes").mkdir()
    assert len(two_scenarios.episode_folders()) == 6
