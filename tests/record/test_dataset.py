"""The dataset on disk: layout, Parquet schemas, meta.json, the event graph, resuming."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pybullet as p
import pytest
from fake_scenes import FakeScenario, FakeWorld
from rdflib import RDF, XSD, Graph, Literal, Namespace

from vrdemo import __version__
from vrdemo.dataset import vocabulary
from vrdemo.record import (
    DatasetError,
    RecordSettings,
    episode_seed,
    record_dataset,
    run_demonstration,
)

KNOWROB = Namespace(vocabulary.KNOWROB)
KNOWROB_SIM = Namespace(vocabulary.KNOWROB_SIM)
VRDEMO = Namespace(vocabulary.VRDEMO)
VRLOG = Namespace(vocabulary.VRLOG)

LABEL = pa.dictionary(pa.int32(), pa.string())
F32 = pa.float32()


def _record(out: Path, count: int, seed: int = 9, jobs: int = 1, kind: str = "pour") -> list:
    scenario = FakeScenario(name="pour", kind=kind, max_steps=300)
    return list(record_dataset(scenario, out, count, seed, RecordSettings(log_rate_hz=60), jobs))


@pytest.fixture(scope="module")
def dataset(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("data")
    _record(out, 2)
    return out


def test_layout_is_hive_partitioned_with_five_files_per_episode(dataset: Path) -> None:
    info = json.loads((dataset / "dataset.json").read_text())
    assert info == {
        "name": dataset.name,
        "schema_version": 3,
        "vrdemo_version": __version__,
        "scenarios": ["pour"],
    }
    episodes = sorted(p.name for p in (dataset / "scenario=pour").iterdir())
    assert episodes == ["episode=000000", "episode=000001"]
    for name in episodes:
        files = sorted(p.name for p in (dataset / "scenario=pour" / name).iterdir())
        assert files == [
            "actions.parquet",
            "events.ttl",
            "frames.parquet",
            "meta.json",
            "particles.parquet",
        ]


def test_frames_schema_and_rows(dataset: Path) -> None:
    path = dataset / "scenario=pour/episode=000000/frames.parquet"
    table = pq.read_table(path)
    expected = [("step", pa.int32()), ("t", pa.float64()), ("model", LABEL), ("link", LABEL)]
    expected += [(c, F32) for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    expected += [(f"aabb_{e}_{a}", F32) for e in ("min", "max") for a in "xyz"]
    assert [(f.name, f.type) for f in table.schema] == expected
    steps = table.column("step").to_numpy()
    assert (steps[1:] >= steps[:-1]).all()
    # 300 steps logged every 4th: steps 0, 4, ..., 300; cup, hand (3 links), table.
    assert len(set(steps)) == 76 and table.num_rows == 76 * 5
    assert table.column("t").to_numpy()[-1] == pytest.approx(1.25)
    models = set(table.column("model").to_pylist())
    assert models == {"cup", "hand", "table"}
    links = set(
        zip(table.column("model").to_pylist(), table.column("link").to_pylist(), strict=True)
    )
    assert ("hand", "finger_left") in links and ("hand", "base") in links
    metadata = pq.ParquetFile(path).metadata
    assert metadata.row_group(0).column(0).compression == "ZSTD"


def test_particles_schema_and_rows(dataset: Path) -> None:
    table = pq.read_table(dataset / "scenario=pour/episode=000000/particles.parquet")
    expected = [("step", pa.int32()), ("t", pa.float64()), ("group", LABEL)]
    expected += [("particle", pa.int32())]
    expected += [(c, F32) for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    assert [(f.name, f.type) for f in table.schema] == expected
    # Particles on their own grid: every 24th step at the default 10 Hz, and the final step.
    steps = sorted(set(table.column("step").to_pylist()))
    assert steps == [*range(0, 300, 24), 300] and table.num_rows == len(steps) * 16
    first = table.filter(pa.compute.equal(table.column("step"), 0))
    assert first.column("particle").to_pylist() == list(range(16))
    assert set(first.column("group").to_pylist()) == {"sauce"}


def test_actions_schema_and_rows(dataset: Path) -> None:
    path = dataset / "scenario=pour/episode=000000/actions.parquet"
    table = pq.read_table(path)
    expected = [("step", pa.int32()), ("t", pa.float64())]
    expected += [(c, F32) for c in ("x", "y", "z", "qx", "qy", "qz", "qw", "grip")]
    assert [(f.name, f.type) for f in table.schema] == expected
    frames = pq.read_table(dataset / "scenario=pour/episode=000000/frames.parquet")
    frame_steps = sorted(set(frames.column("step").to_pylist()))
    assert table.column("step").to_pylist() == frame_steps  # one row per logged step, sorted
    assert table.column("t").to_numpy() == pytest.approx(np.array(frame_steps) / 240)
    assert pq.ParquetFile(path).metadata.row_group(0).column(0).compression == "ZSTD"


class CommandSpy:
    """Wraps a fake hand's set_target to note (step, target) of every command."""

    def __init__(self, world: FakeWorld) -> None:
        self.world = world
        self.commands: list[tuple[int, tuple[float, ...]]] = []
        self._set_target = world.hand.set_target
        world.hand.set_target = self

    def __call__(self, position: Any, orientation: Any, grip: float) -> None:
        self._set_target(position, orientation, grip)
        self.commands.append((self.world.step_index, (*position, *orientation, grip)))

    def in_force_at(self, step: int) -> tuple[float, ...]:
        """The target last commanded at or before `step`."""
        return [target for at, target in self.commands if at <= step][-1]


def test_actions_are_the_targets_the_demonstrator_commanded(tmp_path: Path) -> None:
    # In this process (record_dataset runs episodes in child processes, out of the spy's reach).
    world, demo = FakeScenario(name="grasp", kind="grasp", max_steps=401).build(3)
    spy = CommandSpy(world)
    recording = run_demonstration(world, demo, RecordSettings(log_rate_hz=60))
    recording.actions.write(tmp_path)
    world.close()
    table = pq.read_table(tmp_path / "actions.parquet")
    steps = table.column("step").to_pylist()
    # Logged every 4th step and the final one (401); the grip closes at 0.5 s and opens at 1.5 s.
    assert steps == [*range(0, 401, 4), 401]
    rows = table.to_pylist()
    grips = {round(r["grip"]) for r in rows}
    assert grips == {0, 1}
    for row in rows[:: len(rows) // 10] + rows[-1:]:
        expected = spy.in_force_at(row["step"])
        assert [row[c] for c in ("x", "y", "z", "qx", "qy", "qz", "qw", "grip")] == pytest.approx(
            expected
        )
    # A logged step's action is the command given on that step's state: the grip of step 120
    # (t = 0.5 s) is already closed, while the frame of step 120 shows the open hand.
    assert rows[steps.index(120)]["grip"] == 1.0 and rows[steps.index(116)]["grip"] == 0.0


def test_meta_json_names_the_episode_and_its_outcome(dataset: Path) -> None:
    meta = json.loads((dataset / "scenario=pour/episode=000001/meta.json").read_text())
    assert meta["iri"] == str(VRLOG["pour_000001"])
    assert meta["scenario"] == "pour" and meta["episode"] == "000001"
    assert meta["seed"] == episode_seed(9, 1) and meta["base_seed"] == 9
    assert meta["instruction"] == "pour the sauce"
    assert set(meta["params"]) == {"tilt_deg"}
    assert meta["models"] == {
        "cup": "knowrob:Cup",
        "hand": "knowrob:Hand",
        "table": "knowrob:KitchenTable",
    }
    assert meta["particle_groups"] == {"sauce": {"class": "knowrob:Sauce", "count": 16}}
    assert meta["vrdemo_version"] == __version__
    assert meta["physics"]["dt"] == pytest.approx(1 / 240)
    assert meta["physics"]["log_every_steps"] == 4
    assert meta["physics"]["log_rate_hz"] == pytest.approx(60)
    assert meta["physics"]["particle_log_every_steps"] == 24
    assert meta["physics"]["particle_log_rate_hz"] == pytest.approx(10)
    assert "numSolverIterations" in meta["physics"]["solver"]
    assert meta["steps"] == 300 and meta["sim_seconds"] == pytest.approx(1.25)
    assert isinstance(meta["outcome"]["success"], bool)


def test_event_graph_uses_the_design_vocabulary(dataset: Path) -> None:
    meta = json.loads((dataset / "scenario=pour/episode=000000/meta.json").read_text())
    graph = Graph().parse(dataset / "scenario=pour/episode=000000/events.ttl")
    episode = VRLOG["pour_000000"]
    assert str(episode) == meta["iri"]
    assert (episode, RDF.type, KNOWROB["RobotExperiment"]) in graph
    assert (episode, KNOWROB["taskContext"], Literal("pour the sauce")) in graph
    assert (episode, KNOWROB["endTime"], Literal(1.25, datatype=XSD.double)) in graph
    cup = VRLOG["pour_000000_cup"]
    assert (cup, RDF.type, KNOWROB["Cup"]) in graph
    assert (cup, VRDEMO["modelName"], Literal("cup")) in graph
    sauce = VRLOG["pour_000000_sauce"]
    assert (sauce, RDF.type, KNOWROB["Sauce"]) in graph
    assert (sauce, VRDEMO["particleCount"], Literal(16, datatype=XSD.integer)) in graph
    assert (cup, VRDEMO["particleCount"], None) not in graph
    events = list(graph.objects(episode, KNOWROB["subAction"]))
    assert len(events) == sum(meta["events"].values()) > 0
    for event in events:
        for prop in ("startTime", "endTime"):
            (value,) = graph.objects(event, KNOWROB[prop])
            assert value.datatype == XSD.double
        if (event, RDF.type, KNOWROB_SIM["TouchingSituation"]) in graph:
            assert len(list(graph.objects(event, KNOWROB_SIM["inContact"]))) == 2
    pour = VRLOG["pour_000000_ParticleTranslation_1"]
    assert (pour, KNOWROB["particleType"], VRLOG["pour_000000_sauce"]) in graph
    assert (pour, KNOWROB["objectActedOn"], cup) in graph


def test_both_outcomes_are_measured(dataset: Path) -> None:
    outcomes = [
        json.loads((dataset / f"scenario=pour/episode={i}/meta.json").read_text())["outcome"]
        for i in ("000000", "000001")
    ]
    assert {o["success"] for o in outcomes} == {True, False}


def _stamps(out: Path) -> dict[str, tuple[int, int]]:
    return {
        str(f.relative_to(out)): (f.stat().st_ino, f.stat().st_mtime_ns)
        for f in out.glob("scenario=*/episode=*/*")
    }


def test_more_episodes_keep_the_first_ones_untouched(tmp_path: Path) -> None:
    _record(tmp_path, 1)
    before = _stamps(tmp_path)
    results = _record(tmp_path, 3)
    assert [r.skipped for r in results] == [True, False, False]
    after = _stamps(tmp_path)
    assert {k: after[k] for k in before} == before
    assert len(after) == 15


def test_parallel_jobs_record_the_same_episodes(tmp_path: Path) -> None:
    results = _record(tmp_path / "par", 2, jobs=2)
    assert sorted(r.episode_id for r in results) == ["000000", "000001"]
    assert all(r.error is None for r in results)
    _record(tmp_path / "seq", 2)
    for name in ("frames", "particles"):
        for ep in ("000000", "000001"):
            rel = f"scenario=pour/episode={ep}/{name}.parquet"
            assert pq.read_table(tmp_path / "par" / rel).equals(
                pq.read_table(tmp_path / "seq" / rel)
            )


def test_a_dataset_of_another_schema_version_is_refused(tmp_path: Path) -> None:
    _record(tmp_path, 1)
    info = json.loads((tmp_path / "dataset.json").read_text())
    (tmp_path / "dataset.json").write_text(json.dumps({**info, "schema_version": 1}))
    with pytest.raises(DatasetError, match="schema_version: 1, but this vrdemo records 3"):
        _record(tmp_path, 2)


def test_another_seed_into_the_same_folder_is_refused(tmp_path: Path) -> None:
    _record(tmp_path, 1, seed=9)
    with pytest.raises(DatasetError, match="base_seed"):
        _record(tmp_path, 1, seed=4)


def test_an_episode_that_fails_is_reported_and_leaves_nothing(tmp_path: Path) -> None:
    broken = FakeScenario(name="pour", kind="no such scene")
    results = list(record_dataset(broken, tmp_path, 2, 9, RecordSettings()))
    assert all(r.error is not None and "no such scene" in r.error for r in results)
    assert list((tmp_path / "scenario=pour").iterdir()) == []


def test_fixed_models_are_read_once_and_a_moved_one_is_an_error() -> None:
    # The fake table has mass 0 (fixed): its rows are read at step 0 and copied after that.
    world, demo = FakeScenario(name="pour", kind="pour", max_steps=40).build(0)
    try:
        recording = run_demonstration(world, demo, RecordSettings(log_rate_hz=60))
        table = recording.frames.table()
        rows = table.filter(pa.compute.equal(table.column("model"), "table"))
        assert len(rows) == len(recording.frames.steps)
        assert len(set(rows.column("z").to_pylist())) == 1
    finally:
        world.close()
    # A world that moves a fixed model mid-episode would leave stale rows: refused loudly.
    world, demo = FakeScenario(name="pour", kind="pour", max_steps=40).build(0)
    act = demo.act

    def act_and_shove_the_table() -> bool:
        if world.step_index == 20:
            body = world.models["table"].body_id
            p.resetBasePositionAndOrientation(body, (0, 0, -0.2), (0, 0, 0, 1), world.client)
        return act()

    demo.act = act_and_shove_the_table  # type: ignore[method-assign]
    try:
        with pytest.raises(RuntimeError, match="a fixed model moved"):
            run_demonstration(world, demo, RecordSettings(log_rate_hz=60))
    finally:
        world.close()
