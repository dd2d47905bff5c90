"""Synthetic recorded datasets whose figures we know in advance.

Each episode has the four files of docs/dataset.md, in the recorder's vocabulary
(docs/events.md), logged at 10 Hz for 12 s:

- pancake: the bottle is grasped from 1 s to 6 s, held tilted by 120 degrees from 2 s to
  5 s while drifting ``drift`` metres along x; the batter leaves it from 3 s to 3.5 s (a pour
  event shorter than the tilt, as the recorder sees it); at 7 s (the spatula's grasp) the
  batter lies as an ellipse with axes 5 cm and ``5 cm * ratio`` (roundness ``ratio**2``);
  the spatula slides under it from 8 s and is released at 10 s, turning about its x axis.
- pizza: sauce is poured from the cup (2 s to 3 s), the spoon is grasped from 5 s to 11 s,
  touches the dough from 6 s to 8 s (the spreading) while moving 10 cm along y, and drops
  cheese at 9 s. The sauce is a small cluster before spreading and a line after it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import yaml
from hand_made import write_actions, write_info, write_meta

from vrdemo.dataset import world_digest
from vrdemo.sim.spec import WorldSpec, load_world_spec, world_spec_from

REPO = Path(__file__).resolve().parents[2]
VRLOG = "http://vrdemo.org/kb/log#"
TIMES = np.round(np.arange(0, 121) * 0.1, 6)  # logged at 10 Hz, on the steps of the world's dt
TABLE_TOP = 0.75
PARTICLES = 60
LEFT_IN_BOTTLE = 10  # batter particles that never leave the bottle: not part of the pancake
SAUCE = 20

PIZZA_WORLD = """
name: pizza
table: {size: [1.2, 0.8, 0.75]}
hand: {start: [0.0, 0.3, 0.35]}
objects:
  pizza_dough:
    class: knowrob:Pizza
    fixed: true
    mass: 0.4
    shape: {type: cylinder, radius: 0.14, length: 0.012, offset: [0, 0, 0.006]}
    placement: {x: [0, 0], y: [0, 0]}
  sauce_cup:
    class: knowrob:Cup
    mass: 0.12
    shape: {type: box, size: [0.07, 0.07, 0.08], offset: [0, 0, 0.04]}
    cavity: {size: [0.05, 0.05, 0.07], offset: [0, 0, 0.04]}
    opening: [0, 0, 0.08]
    placement: {x: [0.3, 0.3], y: [-0.2, -0.2]}
  spoon:
    class: knowrob:Spoon
    mass: 0.06
    shape:
      type: compound
      parts:
        head: {type: box, size: [0.07, 0.05, 0.004], offset: [0.035, 0, 0.002]}
        handle: {type: box, size: [0.13, 0.02, 0.012], offset: [-0.065, 0, 0.006]}
    placement: {x: [-0.3, -0.3], y: [0.25, 0.25]}
particles:
  sauce: {class: knowrob:Sauce, count: 20, radius: 0.006, mass: 0.0006, container: sauce_cup}
  cheese: {class: knowrob:Cheese, count: 5, radius: 0.006, mass: 0.0008, container: sauce_cup}
assists:
  spoon: {tool: spoon, tool_part: head, groups: [cheese]}
"""


@dataclass(frozen=True)
class PancakeCase:
    index: int
    ratio: float  # minor over major axis of the pancake: roundness is ratio ** 2
    drift: float  # metres the bottle drifts along x while pouring

    @property
    def roundness(self) -> float:
        return self.ratio**2


PANCAKES = (
    PancakeCase(0, 0.3, 0.10),  # roundness 0.09: class 0-0.25
    PancakeCase(1, 0.6, 0.04),  # 0.36: class 0.25-0.6
    PancakeCase(2, 1.0, 0.004),  # 1.0: class 0.6-1
    PancakeCase(3, 0.95, 0.01),  # 0.9025: class 0.6-1
)


def quaternion_x(angle: float) -> tuple[float, float, float, float]:
    return (math.sin(angle / 2), 0.0, 0.0, math.cos(angle / 2))


def ellipse(a: float, b: float, n: int) -> np.ndarray:
    """n points filling an ellipse evenly (a sunflower pattern: exact second moments)."""
    k = np.arange(n) + 0.5
    r = np.sqrt(k / n)
    angle = k * math.pi * (3 - math.sqrt(5))
    return np.column_stack([a * r * np.cos(angle), b * r * np.sin(angle)])


#: Half extents of the bodies' bounding boxes (the pancake maker and the dough carry what
#: lies on them); a box is centred on the body's position.
HALF_EXTENTS = {"pancake_maker": (0.13, 0.13, 0.02), "pizza_dough": (0.14, 0.14, 0.006)}
SMALL_BOX = (0.03, 0.03, 0.03)


def frames_table(poses: dict[tuple[str, str], np.ndarray]) -> pa.Table:
    """Frames from per-(model, link) (len(TIMES), 7) pose arrays, sorted by step."""
    keys = sorted(poses)
    instants = np.repeat(np.arange(len(TIMES)), len(keys))
    stacked = np.stack([poses[k] for k in keys], axis=1).reshape(-1, 7).astype(np.float32)
    half = np.array([HALF_EXTENTS.get(k[0], SMALL_BOX) for k in keys] * len(TIMES), np.float32)
    boxes = {
        **{f"aabb_min_{a}": stacked[:, i] - half[:, i] for i, a in enumerate("xyz")},
        **{f"aabb_max_{a}": stacked[:, i] + half[:, i] for i, a in enumerate("xyz")},
    }
    return pa.table(
        {
            "step": instants.astype(np.int32),
            "t": TIMES[instants],
            "model": pa.array([k[0] for k in keys] * len(TIMES)).dictionary_encode(),
            "link": pa.array([k[1] for k in keys] * len(TIMES)).dictionary_encode(),
            **{c: stacked[:, i] for i, c in enumerate(("x", "y", "z", "qx", "qy", "qz", "qw"))},
            **boxes,
        }
    )


def particles_table(groups: dict[str, np.ndarray]) -> pa.Table:
    """Particles from per-group (len(TIMES), N, 3) position arrays, sorted by step."""
    parts = []
    for step in range(len(TIMES)):
        for name in sorted(groups):
            positions = groups[name][step]
            n = len(positions)
            parts.append(
                pa.table(
                    {
                        "step": np.full(n, step, np.int32),
                        "t": np.full(n, TIMES[step]),
                        "group": pa.array([name] * n),
                        "particle": np.arange(n, dtype=np.int32),
                        "x": positions[:, 0].astype(np.float32),
                        "y": positions[:, 1].astype(np.float32),
                        "z": positions[:, 2].astype(np.float32),
                        "qx": np.zeros(n, np.float32),
                        "qy": np.zeros(n, np.float32),
                        "qz": np.zeros(n, np.float32),
                        "qw": np.ones(n, np.float32),
                    }
                )
            )
    table = pa.concat_tables(parts)
    return table.set_column(2, "group", table.column("group").dictionary_encode())


def still(x: float, y: float, z: float) -> np.ndarray:
    return np.tile([x, y, z, 0.0, 0.0, 0.0, 1.0], (len(TIMES), 1))


def moving(start: np.ndarray, end: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """A pose that stays at ``start`` until t0, moves evenly to ``end`` until t1, then stays."""
    share = np.clip((TIMES - t0) / (t1 - t0), 0.0, 1.0)[:, None]
    poses = np.tile([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0], (len(TIMES), 1))
    poses[:, :3] = start + share * (end - start)
    return poses


def events_ttl(
    iri: str, objects: dict[str, str], groups: dict[str, tuple[str, int]], events: list[tuple]
) -> str:
    """Turtle of an episode: ``events`` are (class, start, end, {property: [object names]})."""
    lines = [
        "@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .",
        "@prefix knowrob_sim: <http://knowrob.org/kb/knowrob_sim.owl#> .",
        "@prefix vrdemo: <http://vrdemo.org/kb/vrdemo.owl#> .",
        "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .",
        f"<{iri}> a knowrob:RobotExperiment ; knowrob:startTime 0.0 ; "
        f'knowrob:endTime {TIMES[-1]} ; knowrob:taskContext "synthetic" .',
    ]
    for name, cls in objects.items():
        lines.append(f'<{iri}_{name}> a {cls} ; vrdemo:modelName "{name}" .')
    for name, (cls, count) in groups.items():
        lines.append(
            f'<{iri}_{name}> a {cls} ; vrdemo:modelName "{name}" ; vrdemo:particleCount {count} .'
        )
    for n, (cls, start, end, links) in enumerate(events, 1):
        event = f"<{iri}_{cls.split(':')[1]}_{n}>"
        lines.append(f"<{iri}> knowrob:subAction {event} .")
        lines.append(f"{event} a {cls} ; knowrob:startTime {start!r} ; knowrob:endTime {end!r} .")
        for prop, names in links.items():
            for name in names:
                value = f"<{iri}_{name}>" if name in objects or name in groups else name
                lines.append(f"{event} {prop} {value} .")
    return "\n".join(lines) + "\n"


def write_episode(
    root: Path,
    scenario: str,
    index: int,
    objects: dict[str, str],
    groups: dict[str, tuple[str, int]],
    frames: pa.Table,
    particles: pa.Table,
    events: list[tuple],
    world: dict,
) -> None:
    """One episode, recorded (as its meta.json says) in ``world``, a resolved world file."""
    episode_id = f"{index:06d}"
    iri = f"{VRLOG}{scenario}_{episode_id}"
    folder = root / f"scenario={scenario}" / f"episode={episode_id}"
    folder.mkdir(parents=True)
    dt = world["physics"]["dt"]  # the tables' instants as steps of the recorded world
    every = round(0.1 / dt)
    for table, name in ((frames, "frames.parquet"), (particles, "particles.parquet")):
        steps = pc.multiply(table["step"], pa.scalar(every, pa.int32()))
        pq.write_table(table.set_column(0, "step", steps), folder / name)
    write_actions(folder, range(0, len(TIMES) * every, every), dt)
    write_meta(
        folder,
        scenario,
        episode_id,
        models=objects,
        surfaces={},
        particle_groups={g: {"class": c, "count": n} for g, (c, n) in groups.items()},
        steps=(len(TIMES) - 1) * every,  # meta.json's grid: the steps of the files
        sim_seconds=float(TIMES[-1]),
        physics={
            "dt": dt,
            "log_every_steps": every,
            "log_rate_hz": 10.0,
            "particle_log_every_steps": every,
            "particle_log_rate_hz": 10.0,
            "detect_every_steps": every,
            "detect_rate_hz": 10.0,
            "solver": {"numSolverIterations": 10, "fixedTimeStep": dt},
        },
        world=world,
        world_sha256=world_digest(world),
    )
    (folder / "events.ttl").write_text(events_ttl(iri, objects, groups, events))


def resolved(world: WorldSpec) -> dict:
    return world.model_dump(mode="json", by_alias=True)


def pancake_episode(root: Path, case: PancakeCase) -> None:
    world = resolved(load_world_spec(REPO / "worlds" / "pancake.yaml"))
    objects = {
        "batter_bottle": "knowrob:Mondamin",
        "spatula": "knowrob:Spatula",
        "pancake_maker": "knowrob:PancakeMaker",
        "table": "knowrob:Table",
        "hand": "knowrob:Hand",
    }
    bottle = moving(
        np.array([0.3, -0.1, TABLE_TOP + 0.1]),
        np.array([0.3 + case.drift, -0.1, TABLE_TOP + 0.1]),
        2.0,
        5.0,
    )
    for k, t in enumerate(TIMES):
        if 2.0 <= t <= 5.0:
            bottle[k, 3:] = quaternion_x(math.radians(120))
    spatula = moving(
        np.array([-0.25, 0.2, TABLE_TOP]), np.array([0.0, 0.0, TABLE_TOP + 0.05]), 7.0, 10.0
    )
    for k, t in enumerate(TIMES):
        spatula[k, 3:] = quaternion_x(math.pi * min(1.0, max(0.0, (t - 8.0) / 2.0)))
    poses = {
        ("batter_bottle", "base"): bottle,
        ("spatula", "base"): spatula,
        ("pancake_maker", "base"): still(0.0, 0.0, TABLE_TOP + 0.02),
        ("table", "base"): still(0.0, 0.0, TABLE_TOP / 2),
        ("hand", "base"): still(0.0, 0.3, TABLE_TOP + 0.3),
        ("hand", "finger_left"): still(0.0, 0.33, TABLE_TOP + 0.25),
        ("hand", "finger_right"): still(0.0, 0.27, TABLE_TOP + 0.25),
    }
    pancake = ellipse(0.05, 0.05 * case.ratio, PARTICLES - LEFT_IN_BOTTLE)
    in_bottle = np.column_stack(
        [
            np.zeros(PARTICLES) + 0.3,
            np.zeros(PARTICLES) - 0.1,
            TABLE_TOP + 0.05 + 0.001 * np.arange(PARTICLES),
        ]
    )
    on_maker = np.vstack(
        [
            np.column_stack([pancake, np.full(len(pancake), TABLE_TOP + 0.045)]),
            in_bottle[len(pancake) :],
        ]
    )
    batter = np.stack([in_bottle if t < 5.0 else on_maker for t in TIMES])
    write_episode(
        root,
        "pancake",
        case.index,
        objects,
        {"batter": ("knowrob:LiquidTangibleThing", PARTICLES)},
        frames_table(poses),
        particles_table({"batter": batter}),
        [
            (
                "knowrob:GraspingSomething",
                1.0,
                6.0,
                {"knowrob:objectActedOn": ["batter_bottle"], "knowrob:performedBy": ["hand"]},
            ),
            (
                "knowrob_sim:ParticleTranslation",
                3.0,
                3.5,
                {"knowrob:particleType": ["batter"], "knowrob:objectActedOn": ["batter_bottle"]},
            ),
            (
                "knowrob_sim:TouchingSituation",
                3.0,
                12.0,
                {"knowrob_sim:inContact": ["batter", "pancake_maker"]},
            ),
            (
                "knowrob:GraspingSomething",
                7.0,
                10.0,
                {"knowrob:objectActedOn": ["spatula"], "knowrob:performedBy": ["hand"]},
            ),
            (
                "knowrob_sim:TouchingSituation",
                8.0,
                9.5,
                {"knowrob_sim:inContact": ["spatula", "batter"]},
            ),
        ],
        world,
    )


def pizza_episode(root: Path, index: int) -> None:
    objects = {
        "pizza_dough": "knowrob:Pizza",
        "sauce_cup": "knowrob:Cup",
        "spoon": "knowrob:Spoon",
        "hand": "knowrob:Hand",
    }
    poses = {
        ("pizza_dough", "base"): still(0.0, 0.0, TABLE_TOP + 0.006),
        ("sauce_cup", "base"): still(0.3, -0.2, TABLE_TOP),
        ("spoon", "base"): moving(
            np.array([0.0, -0.05, TABLE_TOP + 0.02]),
            np.array([0.0, 0.05, TABLE_TOP + 0.02]),
            6.0,
            8.0,
        ),
        ("hand", "base"): still(0.0, 0.3, TABLE_TOP + 0.3),
    }
    cluster = np.column_stack(
        [0.003 * np.arange(SAUCE) % 0.02, np.zeros(SAUCE), np.full(SAUCE, TABLE_TOP + 0.02)]
    )
    line = np.column_stack(
        [np.zeros(SAUCE), np.linspace(-0.05, 0.05, SAUCE), np.full(SAUCE, TABLE_TOP + 0.02)]
    )
    sauce = np.stack([cluster if t < 7.0 else line for t in TIMES])
    cheese = np.tile(np.array([[0.25, 0.1, TABLE_TOP + 0.01]]), (len(TIMES), 5, 1))
    write_episode(
        root,
        "pizza",
        index,
        objects,
        {"sauce": ("knowrob:Sauce", SAUCE), "cheese": ("knowrob:Cheese", 5)},
        frames_table(poses),
        particles_table({"sauce": sauce, "cheese": cheese}),
        [
            (
                "knowrob:GraspingSomething",
                1.0,
                4.0,
                {"knowrob:objectActedOn": ["sauce_cup"], "knowrob:performedBy": ["hand"]},
            ),
            (
                "knowrob_sim:ParticleTranslation",
                2.0,
                3.0,
                {"knowrob:particleType": ["sauce"], "knowrob:objectActedOn": ["sauce_cup"]},
            ),
            (
                "knowrob_sim:TouchingSituation",
                2.5,
                12.0,
                {"knowrob_sim:inContact": ["sauce", "pizza_dough"]},
            ),
            (
                "knowrob:GraspingSomething",
                5.0,
                11.0,
                {"knowrob:objectActedOn": ["spoon"], "knowrob:performedBy": ["hand"]},
            ),
            (
                "knowrob_sim:TouchingSituation",
                6.0,
                8.0,
                {"knowrob_sim:inContact": ["spoon", "pizza_dough"]},
            ),
            (
                "knowrob_sim:ParticleTranslation",
                9.0,
                9.5,
                {
                    "knowrob:particleType": ["cheese"],
                    "knowrob:objectActedOn": ["spoon"],
                    "vrdemo:particleCount": ["5"],
                },
            ),
        ],
        resolved(world_spec_from(yaml.safe_load(PIZZA_WORLD), "pizza.yaml")),
    )


def write_dataset(root: Path) -> Path:
    """Four pancake episodes (PANCAKES) and one pizza episode; returns the pizza world file."""
    root.mkdir(parents=True)
    write_info(root, ["pancake", "pizza"])
    for case in PANCAKES:
        pancake_episode(root, case)
    pizza_episode(root, 0)  # the same id as a pancake episode: ids are per scenario
    world = root.parent / "pizza.yaml"
    world.write_text(PIZZA_WORLD)
    return world
