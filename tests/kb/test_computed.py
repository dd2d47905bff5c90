"""Computed predicates against numpy, on synthetic episodes whose raw data we know exactly."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hand_made import every_step, write_actions, write_info, write_meta

from vrdemo.kb import DatasetError, KnowledgeBase
from vrdemo.kb.computed import disc_coverage, particles_flipped, roundness
from vrdemo.logic import RuleError

VRLOG = "http://vrdemo.org/kb/log#"


def disc(n: int = 200, radius: float = 0.05, seed: int = 0) -> np.ndarray:
    """A flat pancake: n points spread over a disc in the table plane, a little thick."""
    rng = np.random.default_rng(seed)
    r = radius * np.sqrt(rng.random(n))
    a = 2 * math.pi * rng.random(n)
    z = 0.002 * rng.random(n)
    return np.column_stack([r * np.cos(a), r * np.sin(a), z])


def ellipse(a: float, b: float, n: int = 4000, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    r = np.sqrt(rng.random(n))
    t = 2 * math.pi * rng.random(n)
    return np.column_stack([a * r * np.cos(t), b * r * np.sin(t), np.zeros(n)])


def rotation_x(degrees: float) -> np.ndarray:
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def quaternion_x(degrees: float) -> list[float]:
    h = math.radians(degrees) / 2
    return [math.sin(h), 0.0, 0.0, math.cos(h)]


def write_episode(
    root: Path, index: int, states: list[np.ndarray], spatula_turns: list[float]
) -> str:
    """An episode whose batter takes the given positions at t = 0, 1, 2, ... and whose spatula
    is turned about x by the given angles at the same instants."""
    episode_id = f"{index:06d}"
    iri = f"{VRLOG}pancake_{episode_id}"
    folder = root / "scenario=pancake" / f"episode={episode_id}"
    folder.mkdir(parents=True)
    steps = np.arange(len(states), dtype=np.int32)
    n = len(states[0])
    particles = pa.table(
        {
            "step": np.repeat(steps, n),
            "t": np.repeat(steps.astype(np.float64), n),
            "group": pa.array(["batter"] * (n * len(states))).dictionary_encode(),
            "particle": np.tile(np.arange(n, dtype=np.int32), len(states)),
            **{
                axis: np.concatenate([s[:, k] for s in states]).astype(np.float32)
                for k, axis in enumerate("xyz")
            },
            **{q: np.zeros(n * len(states), np.float32) for q in ("qx", "qy", "qz")},
            "qw": np.ones(n * len(states), np.float32),
        }
    )
    pq.write_table(particles, folder / "particles.parquet")
    quats = np.array([quaternion_x(a) for a in spatula_turns], dtype=np.float32)
    k = len(steps)
    # The spatula moves and turns; the pancake maker stands still: a 0.3 m box around the
    # origin whose top is at z = 0 (the pancake lies on it).
    maker_box = {"aabb_min_x": -0.15, "aabb_min_y": -0.15, "aabb_min_z": -0.04}
    maker_box |= {"aabb_max_x": 0.15, "aabb_max_y": 0.15, "aabb_max_z": 0.0}
    frames = pa.table(
        {
            "step": np.concatenate([steps, steps]),
            "t": np.concatenate([steps, steps]).astype(np.float64),
            "model": pa.array(["spatula"] * k + ["pancake_maker"] * k).dictionary_encode(),
            "link": pa.array(["base"] * (2 * k)).dictionary_encode(),
            "x": np.concatenate([np.linspace(0, 1, k), np.zeros(k)]).astype(np.float32),
            "y": np.zeros(2 * k, np.float32),
            "z": np.zeros(2 * k, np.float32),
            "qx": np.concatenate([quats[:, 0], np.zeros(k)]).astype(np.float32),
            "qy": np.concatenate([quats[:, 1], np.zeros(k)]).astype(np.float32),
            "qz": np.concatenate([quats[:, 2], np.zeros(k)]).astype(np.float32),
            "qw": np.concatenate([quats[:, 3], np.ones(k)]).astype(np.float32),
        }
        | {
            column: np.array([-1.0] * k + [value] * k, np.float32)
            for column, value in maker_box.items()
        }
    )
    pq.write_table(frames, folder / "frames.parquet")
    write_actions(folder, steps)
    write_meta(  # one logged step a second: meta.json's grid is the files'
        folder,
        "pancake",
        episode_id,
        surfaces={},
        models={"spatula": "knowrob:Spatula", "pancake_maker": "knowrob:PancakeMaker"},
        particle_groups={"batter": {"class": "knowrob:LiquidTangibleThing", "count": n}},
        **every_step(len(states) - 1),
    )
    write_info(root, ["pancake"])
    (folder / "events.ttl").write_text(
        f"""@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix vrdemo: <http://vrdemo.org/kb/vrdemo.owl#> .
<{iri}> a knowrob:RobotExperiment ; knowrob:startTime 0.0 ; knowrob:endTime {len(states) - 1}.0 .
<{iri}_batter> a knowrob:LiquidTangibleThing ; vrdemo:modelName "batter" ;
    vrdemo:particleCount {n} .
<{iri}_spatula> a knowrob:Spatula ; vrdemo:modelName "spatula" .
<{iri}_pancake_maker> a knowrob:PancakeMaker ; vrdemo:modelName "pancake_maker" ."""
    )
    return iri


BOTTLE = np.random.default_rng(5).random((300, 3)) * 0.05 + np.array([0.5, 0.5, 0.1])


@pytest.fixture
def dataset(tmp_path: Path) -> tuple[Path, list[str]]:
    root = tmp_path / "data"
    root.mkdir()
    pancake = disc()
    shift = np.array([0.3, -0.1, 0.05])
    iris = [
        # 0: turned over (180 degrees about x) and moved
        write_episode(root, 0, [pancake, pancake @ rotation_x(180).T + shift], [0, 180]),
        # 1: only moved
        write_episode(root, 1, [pancake, pancake + shift], [0, 0]),
        # 2: tilted 30 degrees, not turned over
        write_episode(root, 2, [pancake, pancake @ rotation_x(30).T], [0, 30]),
        # 3: an ellipse with axes 0.08 and 0.04: roundness (b/a)^2 = 0.25
        write_episode(root, 3, [ellipse(0.08, 0.04), ellipse(0.08, 0.04)], [0, 150]),
        # 4: a pancake on the maker turned over, and batter left in a bottle far away
        write_episode(
            root,
            4,
            [np.vstack([pancake, BOTTLE]), np.vstack([pancake @ rotation_x(180).T, BOTTLE])],
            [0, 0],
        ),
    ]
    return root, iris


def test_geometry_against_numpy() -> None:
    points = ellipse(0.08, 0.04)
    expected = np.sort(np.linalg.eigvalsh(np.cov(points.T)))
    assert roundness(points) == pytest.approx(expected[1] / expected[2])
    assert roundness(points) == pytest.approx(0.25, abs=0.02)
    assert roundness(disc(4000)) == pytest.approx(1.0, abs=0.05)
    assert particles_flipped(disc(), disc() @ rotation_x(180).T)
    assert not particles_flipped(disc(), disc() @ rotation_x(30).T)
    assert roundness(disc()[:2]) is None


def test_flip_by_particles_and_by_orientation(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    flips = [kb.ask(f"check_model_flip('{iri}', batter, 0, 1, F)")[0]["F"] for iri in iris[:3]]
    assert flips == [True, False, False]
    by_class = kb.ask(f"check_model_flip('{iris[0]}', knowrob:'LiquidTangibleThing', 0, 1, F)")
    assert by_class == [{"F": True}]
    spatula = [kb.ask(f"check_model_flip('{iri}', spatula, 0, 1, F)")[0]["F"] for iri in iris]
    assert spatula == [True, False, False, True, False]
    assert kb.ask(f"check_model_flip('{iris[0]}', batter, 0, 1, F), F == @true") != []


def test_roundness_pose_trajectory_particles(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    [answer] = kb.ask(f"pancake_roundness('{iris[3]}', batter, 0.5, R)")
    assert answer["R"] == pytest.approx(0.25, abs=0.02)
    assert kb.ask(f"get_pancake_roundness('{iris[3]}', batter, 0.5, R)") == [answer]
    [pose] = kb.ask(f"pose_at('{iris[2]}', spatula, 1.5, P)")
    assert pose["P"][:3] == pytest.approx([1.0, 0.0, 0.0])
    assert pose["P"][3:] == pytest.approx(quaternion_x(30), abs=1e-6)
    [path] = kb.ask(f"trajectory('{iris[1]}', spatula, 0, 1, Points)")
    assert [p[0] for p in path["Points"]] == [0.0, 1.0]
    [points] = kb.ask(f"particles_at('{iris[1]}', batter, 1, Points)")
    assert len(points["Points"]) == 200
    assert points["Points"][0][0] == 0


def test_many_calls_are_one_round_trip_per_batch(dataset: tuple[Path, list[str]]) -> None:
    root, _ = dataset
    kb = KnowledgeBase.open(root)
    kb.program.consult_text("ep(E) :- rdf_has(E, rdf:type, knowrob:'RobotExperiment').", "<test>")
    before = kb.raw().round_trips
    rows = kb.ask("ep(E), pancake_roundness(E, batter, 0, R)")
    assert len(rows) == 5
    assert kb.raw().round_trips - before == 2  # the files' timelines, then the particles
    before = kb.raw().round_trips
    assert kb.ask("ep(E), pancake_roundness(E, batter, 0.5, R)") != []
    assert kb.raw().round_trips - before == 1  # timelines are read once per file
    one_by_one = [
        kb.ask(f"pancake_roundness('{row['E'].full}', batter, 0, R)")[0]["R"] for row in rows
    ]
    assert [row["R"] for row in rows] == one_by_one


def test_unbound_input_unknown_episode_and_model(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    with pytest.raises(RuleError, match=r"pancake_roundness/4: T \(argument 3\) must be bound"):
        kb.ask(f"pancake_roundness('{iris[0]}', batter, T, R)")
    with pytest.raises(
        RuleError, match=r"pancake_roundness/4: no episode nowhere \(\d+ episodes; "
    ):
        kb.ask("pancake_roundness(nowhere, batter, 0, R)")
    with pytest.raises(RuleError, match="episode pancake_000000 has no model 'flour'"):
        kb.ask(f"pancake_roundness('{iris[0]}', flour, 0, R)")
    with pytest.raises(RuleError, match="spatula is not a particle group"):
        kb.ask(f"pancake_roundness('{iris[0]}', spatula, 0, R)")


def test_corrupt_parquet_names_the_file(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    damaged = root / "scenario=pancake" / "episode=000001" / "particles.parquet"
    damaged.write_bytes(b"not parquet at all")
    with pytest.raises(DatasetError) as error:
        kb.ask(f"pancake_roundness('{iris[1]}', batter, 0, R)")
    assert str(damaged) in str(error.value)


def test_missing_file_names_the_file(dataset: tuple[Path, list[str]]) -> None:
    root, _ = dataset
    missing = root / "scenario=pancake" / "episode=000002" / "frames.parquet"
    missing.unlink()
    with pytest.raises(DatasetError, match=r"frames\.parquet: missing"):
        KnowledgeBase.open(root)


def test_knowrob_time_points_compare_in_time() -> None:
    """exp1.owl gives times as TimePoint IRIs: the fluid flow happens during the holding."""
    fixture = Path(__file__).parent.parent / "fixtures" / "knowrob" / "exp1.owl"
    kb = KnowledgeBase()
    kb.load_experiments(fixture)
    kb.program.consult_text(
        ":- prefix(sim, 'http://knowrob.org/kb/knowrob_sim.owl#').\n"
        "ev(E) :- rdf_has(E, knowrob:startTime, _).",
        "<test>",
    )
    assert kb.ask("comp_duringI(sim:'FluidFlow_Rsdjj4sj', sim:'HoldingAnObject_Rsdjj4sj')") == [{}]
    assert kb.ask("comp_beforeI(sim:'FluidFlow_Rsdjj4sj', sim:'HoldingAnObject_Rsdjj4sj')") == []
    assert kb.ask("aggregate_all(count, ev(_), N)") == [{"N": 2}]


def test_on_a_support_takes_only_the_particles_lying_on_it(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    on_maker = "on(batter, knowrob:'PancakeMaker')"
    assert kb.ask(f"check_model_flip('{iris[4]}', {on_maker}, 0, 1, F)") == [{"F": True}]
    # all the batter, bottle included, mostly stood still: not turned over as a whole
    assert kb.ask(f"check_model_flip('{iris[4]}', batter, 0, 1, F)") == [{"F": False}]
    [points] = kb.ask(f"particles_at('{iris[4]}', {on_maker}, 0, P)")
    assert len(points["P"]) == 200
    assert kb.ask(f"particle_count('{iris[4]}', {on_maker}, 1, N)") == [{"N": 200}]
    assert kb.ask(f"particle_count('{iris[4]}', batter, 1, N)") == [{"N": 500}]
    [whole] = kb.ask(f"pancake_roundness('{iris[4]}', batter, 0, R)")
    [pancake] = kb.ask(f"pancake_roundness('{iris[4]}', {on_maker}, 0, R)")
    assert pancake["R"] == pytest.approx(1.0, abs=0.15) and whole["R"] < 0.5
    with pytest.raises(RuleError, match="takes a particle group and a model"):
        kb.ask(f"pancake_roundness('{iris[4]}', on(spatula, batter), 0, R)")


def with_surfaces(root: Path, index: int, surfaces: dict) -> None:
    meta = root / "scenario=pancake" / f"episode={index:06d}" / "meta.json"
    meta.write_text(json.dumps(json.loads(meta.read_text()) | {"surfaces": surfaces}))


def test_on_a_round_support_takes_its_disc_not_its_box(tmp_path: Path) -> None:
    # The maker's box spans +-0.15 m with its top at z = 0; its face is the disc of 0.15 m.
    # Particles: 200 on the disc, 4 in the box's corners (over the box, off the disc), at the
    # face's height.
    corners = np.array([[0.14, 0.14, 0.001], [-0.14, 0.14, 0.0], [0.14, -0.14, 0.0]])
    corners = np.vstack([corners, [[-0.14, -0.14, 0.002]]])
    batter = np.vstack([disc(radius=0.1), corners])
    root = tmp_path / "data"
    root.mkdir()
    iri = write_episode(root, 0, [batter, batter], [0, 0])
    on_maker = f"particle_count('{iri}', on(batter, knowrob:'PancakeMaker'), 0, N)"
    assert KnowledgeBase.open(root).ask(on_maker) == [{"N": 204}]  # no face: the box
    disc_face = {"shape": "disc", "centre": [0.0, 0.0, 0.0], "radius": 0.15}
    with_surfaces(root, 0, {"pancake_maker": disc_face})
    assert KnowledgeBase.open(root).ask(on_maker) == [{"N": 200}]
    # A rectangle face of the same box takes the corners; one shifted off them does not.
    square = {"shape": "rectangle", "centre": [0.0, 0.0, 0.0], "half_size": [0.15, 0.15]}
    with_surfaces(root, 0, {"pancake_maker": square})
    assert KnowledgeBase.open(root).ask(on_maker) == [{"N": 204}]
    # The face is placed by the support's pose: raised 5 cm, it is above all the batter's
    # band (2 cm under the face at most), so nothing lies on it.
    with_surfaces(root, 0, {"pancake_maker": disc_face | {"centre": [0.0, 0.0, 0.05]}})
    assert KnowledgeBase.open(root).ask(on_maker) == [{"N": 0}]


def test_a_support_face_turns_with_the_support(tmp_path: Path) -> None:
    # A strip face (0.15 by 0.02 m half sizes) along the maker's x axis, the maker turned 45
    # degrees about z: particles on the world diagonal lie on it, those on the world x axis not.
    along = np.column_stack([np.linspace(0.02, 0.1, 5)] * 2 + [np.zeros(5)])
    across = np.column_stack([np.linspace(0.02, 0.1, 5), np.zeros(5), np.zeros(5)])
    batter = np.vstack([along, across])
    root = tmp_path / "data"
    root.mkdir()
    iri = write_episode(root, 0, [batter, batter], [0, 0])
    frames_path = root / "scenario=pancake" / "episode=000000" / "frames.parquet"
    frames = pq.read_table(frames_path)
    maker = np.array(frames.column("model").to_pylist()) == "pancake_maker"
    half_turn = math.radians(45) / 2
    for column, value in (("qz", math.sin(half_turn)), ("qw", math.cos(half_turn))):
        values = np.where(maker, value, frames.column(column).to_numpy()).astype(np.float32)
        frames = frames.set_column(frames.schema.get_field_index(column), column, pa.array(values))
    pq.write_table(frames, frames_path)
    strip = {"shape": "rectangle", "centre": [0.0, 0.0, 0.0], "half_size": [0.15, 0.02]}
    with_surfaces(root, 0, {"pancake_maker": strip})
    kb = KnowledgeBase.open(root)
    [answer] = kb.ask(f"particles_at('{iri}', on(batter, pancake_maker), 0, P)")
    # All five on the diagonal; of those on the x axis only the first, 2 cm out: 1.4 cm off
    # the strip's axis, within its 2 cm.
    assert sorted(int(row[0]) for row in answer["P"]) == [0, 1, 2, 3, 4, 5]


def test_a_malformed_surface_names_meta_json_and_the_field(tmp_path: Path) -> None:
    root = tmp_path / "data"
    root.mkdir()
    iri = write_episode(root, 0, [disc(), disc()], [0, 0])
    with_surfaces(root, 0, {"pancake_maker": {"shape": "triangle", "centre": [0, 0, 0]}})
    with pytest.raises(DatasetError, match=r"meta\.json: surfaces\.pancake_maker: unknown kind"):
        KnowledgeBase.open(root).ask(f"particles_at('{iri}', on(batter, pancake_maker), 0, P)")
    with_surfaces(root, 0, {"pancake_maker": {"shape": "disc", "centre": [0, 0]}})
    with pytest.raises(DatasetError, match=r"surfaces\.pancake_maker\.centre\.2: missing"):
        KnowledgeBase.open(root).ask(f"particles_at('{iri}', on(batter, pancake_maker), 0, P)")
    with_surfaces(root, 0, {"pancake_maker": {"shape": "disc", "centre": [0, 0, 0]}})
    with pytest.raises(DatasetError, match=r"surfaces\.pancake_maker\.radius: missing"):
        KnowledgeBase.open(root).ask(f"particles_at('{iri}', on(batter, pancake_maker), 0, P)")


def test_a_meta_json_with_another_episodes_iri_is_an_error(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    meta = root / "scenario=pancake" / "episode=000001" / "meta.json"
    meta.write_text(json.dumps(json.loads(meta.read_text()) | {"iri": iris[0]}))
    episode = KnowledgeBase.open(root).episodes[iris[1]]  # the IRI is the folder's
    with pytest.raises(DatasetError, match=r"iri: .*, but the episode's folder says"):
        episode.meta  # noqa: B018 (read on first use)


def test_coverage_of_a_round_support() -> None:
    box = np.array([-0.15, -0.15, -0.04, 0.15, 0.15, 0.0])
    grid = np.stack(np.meshgrid(*[np.linspace(-0.149, 0.149, 200)] * 2), -1).reshape(-1, 2)
    everywhere = np.column_stack([grid, np.zeros(len(grid))])
    assert disc_coverage(everywhere, box, 0.03) == pytest.approx(1.0)
    half = everywhere[everywhere[:, 0] > 0]
    assert disc_coverage(half, box, 0.03) == pytest.approx(0.5)
    assert disc_coverage(everywhere[:0], box, 0.03) == 0.0


def test_coverage_predicate(dataset: tuple[Path, list[str]]) -> None:
    root, iris = dataset
    kb = KnowledgeBase.open(root)
    on_maker = "on(batter, knowrob:'PancakeMaker')"
    [answer] = kb.ask(f"coverage('{iris[4]}', {on_maker}, 0, 0.03, C)")
    points = disc()  # the pancake of episode 4 lies on the maker at t = 0
    box = np.array([-0.15, -0.15, -0.04, 0.15, 0.15, 0.0])
    assert answer["C"] == pytest.approx(disc_coverage(points, box, 0.03), abs=1e-6)
    assert 0 < answer["C"] < 0.5  # a 5 cm pancake on a 15 cm maker
    with pytest.raises(RuleError, match="coverage/5 takes on"):
        kb.ask(f"coverage('{iris[4]}', batter, 0, 0.03, C)")
