"""The LeRobot v3.0 export read back with pyarrow and compared with the source, episode by
episode."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from vrdemo.dataset import Dataset, Episode
from vrdemo.export import export_lerobot
from vrdemo.export.frames import POSE

pytestmark = pytest.mark.filterwarnings("error")


@pytest.fixture(scope="module")
def exported(dataset: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("lerobot") / "export"
    export_lerobot(dataset, out, scenario=first_scenario(dataset))
    return out


def first_scenario(dataset: Path) -> str:
    return min(e.scenario for e in Dataset.open(dataset).episodes.values())


def info_of(out: Path) -> dict[str, Any]:
    return json.loads((out / "meta/info.json").read_text())


def episode_rows(out: Path) -> list[dict[str, Any]]:
    return pq.read_table(out / "meta/episodes/chunk-000/file-000.parquet").to_pylist()


def sources(dataset: Path, out: Path) -> list[tuple[int, Episode]]:
    """(export episode index, source episode) from the episodes' provenance columns."""
    by_iri = Dataset.open(dataset).episodes
    return [(r["episode_index"], by_iri[r["vrdemo/source_iri"]]) for r in episode_rows(out)]


def same_pose(exported: Any, logged: list[float]) -> bool:
    """A pose equal to the logged one, its quaternion up to sign (q and -q are one rotation:
    the export keeps each series' signs continuous)."""
    exported = np.asarray(exported, dtype=np.float64)
    logged_array = np.asarray(logged, dtype=np.float64)
    close = np.allclose(exported[:3], logged_array[:3], rtol=1e-6, atol=1e-7)
    q, r = exported[3:7], logged_array[3:7]
    return close and (np.allclose(q, r, atol=1e-6) or np.allclose(q, -r, atol=1e-6))


def data_table(out: Path) -> dict[str, np.ndarray]:
    table = pq.read_table(out / "data/chunk-000/file-000.parquet")
    return {name: np.array(table.column(name).to_pylist()) for name in table.column_names}


def test_layout_and_info(exported: Path) -> None:
    info = info_of(exported)
    assert info["codebase_version"] == "v3.0"
    assert info["data_path"] == "data/chunk-{chunk_index:03d}/file-{file_index:03d}.parquet"
    assert info["splits"] == {"train": f"0:{info['total_episodes']}"}
    for name in ("timestamp", "frame_index", "episode_index", "index", "task_index"):
        assert info["features"][name]["shape"] == [1]
    for name, feature in info["features"].items():
        if feature["shape"] != [1]:
            assert len(feature["names"]) == feature["shape"][0], name
    table = pq.read_table(exported / "data/chunk-000/file-000.parquet")
    assert table.num_rows == info["total_frames"]
    assert table.column_names == list(info["features"])
    for name, feature in info["features"].items():
        column_type = table.schema.field(name).type
        if feature["shape"] != [1]:
            assert column_type.list_size == feature["shape"][0]


def test_frames_match_the_source_episode_by_episode(dataset: Path, exported: Path) -> None:
    columns = data_table(exported)
    pairs = sources(dataset, exported)
    assert len(pairs) == info_of(exported)["total_episodes"]
    start = 0
    for index, episode in pairs:
        every = episode.meta.physics.log_every_steps
        frames = pq.read_table(episode.frames).to_pylist()
        hand = [r for r in frames if r["model"] == "hand" and r["link"] == "base"]
        on_grid = [r for r in hand if r["step"] % every == 0]
        rows = slice(start, start + len(on_grid))
        assert (columns["episode_index"][rows] == index).all()
        assert list(columns["frame_index"][rows]) == list(range(len(on_grid)))
        assert list(columns["index"][rows]) == list(range(rows.start, rows.stop))
        state = columns["observation.state"][rows]
        for k in (0, len(on_grid) // 2, len(on_grid) - 1):
            assert same_pose(state[k][:7], [on_grid[k][c] for c in POSE])
            assert columns["timestamp"][rows][k] == pytest.approx(on_grid[k]["t"], abs=1e-5)
        actions = {
            r["step"]: r for r in pq.read_table(episode.folder / "actions.parquet").to_pylist()
        }
        action = columns["action"][rows]
        for k in (0, 1, len(on_grid) // 3, len(on_grid) // 2, len(on_grid) - 1):
            logged = actions[on_grid[k]["step"]]
            assert same_pose(action[k][:7], [logged[c] for c in POSE])
            assert action[k][7] == logged["grip"]  # float32 both
        done = columns["next.done"][rows]
        assert done[-1] and not done[:-1].any()
        success = columns["next.success"][rows]
        assert success[-1] == episode.meta.success and not success[:-1].any()
        start = rows.stop
    assert start == len(columns["index"])


def test_objects_and_particles_match_the_source(dataset: Path, exported: Path) -> None:
    info = info_of(exported)
    columns = data_table(exported)
    env_names = info["features"]["observation.environment_state"]["names"]
    slot_names = info["features"]["observation.particles_mask"]["names"]
    index, episode = sources(dataset, exported)[-1]
    every = episode.meta.physics.log_every_steps
    rows = np.flatnonzero(columns["episode_index"] == index)
    k = len(rows) // 2
    step = k * every
    frames = [r for r in pq.read_table(episode.frames).to_pylist() if r["step"] == step]
    env = columns["observation.environment_state"][rows[k]]
    for r in frames:
        if r["model"] != "hand" and r["link"] == "base":
            at = env_names.index(f"{r['model']}.x")
            assert same_pose(env[at : at + 7], [r[c] for c in POSE])
    # Particles are logged on their own grid: a frame holds the latest particle step at or
    # before it. Check the middle frame and, where the grids differ, the frame after it.
    logged = np.unique(pq.read_table(episode.particles, columns=["step"]).column("step"))
    for frame in (k, k + 1):
        held = int(logged[np.searchsorted(logged, frame * every, side="right") - 1])
        particles = pq.read_table(
            episode.particles,
            filters=[("step", "=", held)],
            columns=["group", "particle", "x", "y", "z"],
        ).to_pylist()
        positions = columns["observation.particles"][rows[frame]].reshape(-1, 3)
        mask = columns["observation.particles_mask"][rows[frame]]
        assert particles and mask.sum() == len(particles)
        for p in particles[:: max(1, len(particles) // 20)]:
            slot = slot_names.index(f"{p['group']}.{p['particle']}")
            assert mask[slot]
            assert positions[slot] == pytest.approx([p["x"], p["y"], p["z"]])


def test_episodes_tasks_and_provenance(dataset: Path, exported: Path) -> None:
    info = info_of(exported)
    episodes = episode_rows(exported)
    assert [e["episode_index"] for e in episodes] == list(range(info["total_episodes"]))
    assert episodes[0]["dataset_from_index"] == 0
    for before, after in itertools.pairwise(episodes):
        assert after["dataset_from_index"] == before["dataset_to_index"]
    assert episodes[-1]["dataset_to_index"] == info["total_frames"]
    for e in episodes:
        assert e["length"] == e["dataset_to_index"] - e["dataset_from_index"]
        assert (e["data/chunk_index"], e["data/file_index"]) == (0, 0)
        assert e["stats/index/min"] == [e["dataset_from_index"]]
        assert e["stats/index/max"] == [e["dataset_to_index"] - 1]
        assert e["stats/frame_index/count"] == [e["length"]]
    tasks_table = pq.read_table(exported / "meta/tasks.parquet")
    assert tasks_table.schema.pandas_metadata["index_columns"] == ["task"]
    tasks = {r["task"]: r["task_index"] for r in tasks_table.to_pylist()}
    assert len(tasks) == info["total_tasks"]
    frames = pq.read_table(exported / "data/chunk-000/file-000.parquet").to_pydict()
    for index, episode in sources(dataset, exported):
        row = episodes[index]
        assert row["vrdemo/seed"] == episode.meta.seed
        assert (row["vrdemo/scenario"], row["vrdemo/source_episode"]) == (
            episode.scenario,
            episode.id,
        )
        meta = episode.meta.model_dump(mode="json", by_alias=True, exclude_none=True)
        for key in ("params", "outcome", "physics"):
            assert json.loads(row[f"vrdemo/{key}"]) == meta[key]
        assert row["vrdemo/success"] == episode.meta.success
        demonstrator = meta["demonstrator"]
        assert row["vrdemo/demonstrator"] == (
            demonstrator and json.dumps(demonstrator, sort_keys=True)
        )
        assert row["tasks"] == [episode.meta.instruction]
        assert episode.meta.instruction in tasks
        # Every frame names its source too (LeRobot's delete and split keep frame columns).
        rows = range(row["dataset_from_index"], row["dataset_to_index"])
        assert {frames["vrdemo.source_iri"][k] for k in rows} == {episode.iri}
    assert not (exported / "meta/vrdemo").exists()


def test_stats_agree_with_the_data(exported: Path) -> None:
    info = info_of(exported)
    stats = json.loads((exported / "meta/stats.json").read_text())
    columns = data_table(exported)
    numeric = {n for n, f in info["features"].items() if f["dtype"] != "string"}
    assert set(stats) == numeric
    for name, values in columns.items():
        if name not in numeric:
            continue
        x = values.astype(np.float64).reshape(len(values), -1)
        s = stats[name]
        assert s["count"] == [info["total_frames"]]
        assert s["min"] == pytest.approx(x.min(axis=0))
        assert s["max"] == pytest.approx(x.max(axis=0))
        assert s["mean"] == pytest.approx(x.mean(axis=0), rel=1e-6, abs=1e-6)
        assert s["std"] == pytest.approx(x.std(axis=0), rel=1e-4, abs=1e-5)
        for q in ("q01", "q10", "q50", "q90", "q99"):
            assert (np.array(s[q]) >= x.min(axis=0) - 1e-9).all()
            assert (np.array(s[q]) <= x.max(axis=0) + 1e-9).all()


def test_card_names_counts_and_outcomes(exported: Path) -> None:
    info = info_of(exported)
    card = (exported / "README.md").read_text()
    assert card.startswith("---\n")
    assert f"| episodes | {info['total_episodes']} |" in card
    assert f"| frames | {info['total_frames']} |" in card
    for name in info["features"]:
        assert f"`{name}`" in card


def test_same_dataset_same_export(dataset: Path, exported: Path, tmp_path: Path) -> None:
    again = tmp_path / "again"
    export_lerobot(dataset, again, scenario=first_scenario(dataset))
    for path in sorted(p for p in exported.rglob("*") if p.is_file()):
        assert (again / path.relative_to(exported)).read_bytes() == path.read_bytes(), path


def test_quaternions_are_continuous_in_every_episode(exported: Path) -> None:
    """q and -q are one rotation: no series flips sign between consecutive frames."""
    info = info_of(exported)
    columns = data_table(exported)
    series = [("observation.state", 3), ("action", 3)]
    env_names = info["features"]["observation.environment_state"]["names"]
    series += [
        ("observation.environment_state", k) for k, n in enumerate(env_names) if n.endswith(".qx")
    ]
    episodes = columns["episode_index"]
    checked = 0
    for name, at in series:
        q = columns[name][:, at : at + 4].astype(np.float64)
        same_episode = episodes[1:] == episodes[:-1]
        dots = np.einsum("ij,ij->i", q[1:], q[:-1])[same_episode]
        assert dots.min() >= 0, name
        checked += len(dots)
    assert checked > 0
    state, action = columns["observation.state"], columns["action"]
    for start in np.flatnonzero(columns["frame_index"] == 0):
        assert state[start, 6] >= 0  # the hand's first orientation has qw >= 0
        assert state[start, 3:7] @ action[start, 3:7] >= 0  # the target's is nearest it


def test_no_feature_is_a_type_lerobot_cannot_normalise(exported: Path) -> None:
    """LeRobot's normalisers subtract a mean from observations and actions: no bool there."""
    for name, feature in info_of(exported)["features"].items():
        if name.startswith(("observation.", "action")):
            assert feature["dtype"] in ("float32", "video"), name


def test_memory_holds_one_episode_at_a_time(dataset: Path, tmp_path: Path) -> None:
    """What pyarrow holds does not grow with the episodes (the writers' own buffers settle
    after the first two)."""
    allocated: list[int] = []
    export_lerobot(
        dataset,
        tmp_path / "out",
        scenario=first_scenario(dataset),
        progress=lambda _: allocated.append(pa.total_allocated_bytes()),
    )
    assert len(allocated) >= 3
    assert max(allocated[1:]) <= allocated[1] + 1_000_000
