"""Synthetic pancake datasets: event graphs in exactly the vocabulary the recorder writes.

    python bench/synthetic.py OUT_DIR -n 1000 [--seed 7]

writes ``OUT_DIR/dataset.json``, ``OUT_DIR/ontology.ttl`` (the class axioms the rules need)
and, per episode, ``scenario=pancake/episode=<id>/events.ttl`` plus a ``meta.json`` of the
recorder's schema (vrdemo.dataset) whose outcome is the one the events were drawn to show
(``success``, ``failure``) and which says ``synthetic``. There are no Parquet files: this feeds
the symbolic side (loading, rdf_has, Allen relations); bench/synthetic_raw.py adds them.
A folder that already holds the dataset of the same size and seed, written by this same
generator, is kept (``ensure_dataset``): the benchmarks reuse their datasets across runs.

Vocabulary (docs/events.md): the episode
``vrlog:pancake_<id>`` is a ``knowrob:RobotExperiment`` with ``knowrob:startTime``,
``knowrob:endTime`` (``xsd:double`` seconds) and ``knowrob:taskContext``; objects are
``vrlog:pancake_<id>_<model>`` typed with their world class and carrying ``vrdemo:modelName``
(the batter also its ``vrdemo:particleCount``, BATTER_PARTICLES);
events ``vrlog:pancake_<id>_<EventClass>_<n>`` hang off the episode by ``knowrob:subAction``.
Model names (table, pancake_maker, bottle, spatula, hand; particle group batter) are the
ones this generator assumes the pancake world uses.

An episode shows, on a 30-50 s time line: the bottle (``knowrob:Mondamin``) resting on the table,
grasped by the hand; a ``knowrob_sim:ParticleTranslation`` of the batter out of the bottle
during the grasp; the batter touching the pancake maker from then on; the spatula grasped after
the bottle is put down; the spatula touching the maker and the batter (sliding under, flipping).
As in the physics, the batter also touches the inside of its bottle until the pouring ends:
a spill check must not count the container as a spill. The pour and each touching situation
of the batter carry ``vrdemo:particleCount`` (how many particles took part): a spill is
SPILLED_PARTICLES of them on the table, over the rules' 5% tolerance.
About 60 % of episodes succeed; the others fail in one way each (``FAILURES``). The same seed
gives the same files, and episode ``k`` is the same whatever the number of episodes.
"""

from __future__ import annotations

import argparse
import hashlib
import inspect
import json
import random
import shutil
from collections import Counter
from pathlib import Path

from vrdemo import __version__
from vrdemo.dataset import SCHEMA_VERSION, DatasetInfo, EpisodeMeta, Layout, dump
from vrdemo.dataset.layout import EVENTS_FILE, META_FILE

FAILURES = (
    "spill",  # some batter also touches the table
    "no_pour",  # the bottle is grasped but no batter leaves it
    "spatula_first",  # the spatula is grasped (and put back) before the bottle
    "missed_pancake",  # the spatula touches the maker but never the batter
    "no_spatula",  # the spatula is never grasped
)
SUCCESS_SHARE = 0.6
DT = 1 / 120  # the physics step the synthetic episodes claim (meta.json physics)
BATTER_PARTICLES = 300  # the group's size (vrdemo:particleCount of the batter)
SPILLED_PARTICLES = 30  # a spill: a tenth of the batter, over the rules' 5% tolerance

PREFIXES = """\
@prefix rdf: <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
@prefix knowrob: <http://knowrob.org/kb/knowrob.owl#> .
@prefix knowrob_sim: <http://knowrob.org/kb/knowrob_sim.owl#> .
@prefix vrdemo: <http://vrdemo.org/kb/vrdemo.owl#> .
@prefix vrlog: <http://vrdemo.org/kb/log#> .
"""

ONTOLOGY = (
    PREFIXES
    + """
knowrob:Mondamin rdfs:subClassOf knowrob:Container .
knowrob:PancakeMaker rdfs:subClassOf knowrob:HeatingDevice .
knowrob:Spatula rdfs:subClassOf knowrob:CookingUtensil .
knowrob:KitchenTable rdfs:subClassOf knowrob:Table .
knowrob:LiquidTangibleThing rdfs:subClassOf knowrob:TangibleThing .
knowrob:GraspingSomething rdfs:subClassOf knowrob_sim:SimulationEvent .
knowrob_sim:ParticleTranslation rdfs:subClassOf knowrob_sim:SimulationEvent .
knowrob_sim:TouchingSituation rdfs:subClassOf knowrob_sim:SimulationEvent .
knowrob_sim:SimulationEvent rdfs:subClassOf knowrob:Event .
"""
)

MODELS = {
    "table": "knowrob:KitchenTable",
    "pancake_maker": "knowrob:PancakeMaker",
    "bottle": "knowrob:Mondamin",
    "spatula": "knowrob:Spatula",
    "hand": "knowrob:Hand",
    "batter": "knowrob:LiquidTangibleThing",
}


def episode_plan(seed: int, index: int) -> tuple[str | None, list[tuple[str, float, float, dict]]]:
    """The failure (None: success) and events ``(class, start, end, links)`` of one episode;
    ``links`` maps ``grasped``/``particles``/``source``/``contact`` to model names."""
    rng = random.Random(seed * 1_000_003 + index)
    failure = None if rng.random() < SUCCESS_SHARE else rng.choice(FAILURES)
    t = lambda lo, hi: round(rng.uniform(lo, hi), 3)  # noqa: E731 - one-line draw helper
    grasp_bottle = (t(1.0, 3.0), t(12.0, 16.0))
    pour = (round(grasp_bottle[0] + t(2.0, 3.5), 3), round(grasp_bottle[1] - t(1.0, 2.5), 3))
    spatula_start = round(grasp_bottle[1] + t(1.5, 4.0), 3)
    grasp_spatula = (spatula_start, round(spatula_start + t(9.0, 14.0), 3))
    end = round(grasp_spatula[1] + t(2.0, 6.0), 3)
    if failure == "spatula_first":
        shift = grasp_spatula[1] - grasp_bottle[0] + t(1.0, 2.0)
        grasp_bottle = (round(grasp_bottle[0] + shift, 3), round(grasp_bottle[1] + shift, 3))
        pour = (round(pour[0] + shift, 3), round(pour[1] + shift, 3))
        grasp_spatula = (1.0, round(1.0 + t(6.0, 9.0), 3))
        end = round(grasp_bottle[1] + t(3.0, 6.0), 3)
    landing = round(pour[0] + t(0.2, 0.5), 3)
    slide = (round(grasp_spatula[0] + t(2.0, 4.0), 3), round(grasp_spatula[1] - t(1.0, 2.0), 3))

    events: list[tuple[str, float, float, dict]] = [
        ("TouchingSituation", 0.0, end, {"contact": ("table", "pancake_maker")}),
        ("TouchingSituation", 0.0, grasp_bottle[0], {"contact": ("bottle", "table")}),
        ("GraspingSomething", *grasp_bottle, {"grasped": "bottle"}),
    ]
    # The batter touches the inside of its bottle until the pouring ends (or for ever).
    held = end if failure == "no_pour" else pour[1]
    every = BATTER_PARTICLES
    events.append(
        ("TouchingSituation", 0.0, held, {"contact": ("batter", "bottle"), "count": every})
    )
    if failure != "no_pour":
        poured = {"particles": "batter", "source": "bottle", "count": every}
        events.append(("ParticleTranslation", *pour, poured))
        on_maker = every - SPILLED_PARTICLES if failure == "spill" else every
        contact = {"contact": ("batter", "pancake_maker"), "count": on_maker}
        events.append(("TouchingSituation", landing, end, contact))
        if failure == "spill":
            spill = round(rng.uniform(pour[0], pour[1]), 3)
            spilled = {"contact": ("batter", "table"), "count": SPILLED_PARTICLES}
            events.append(("TouchingSituation", spill, end, spilled))
    events.append(("TouchingSituation", grasp_bottle[1], end, {"contact": ("bottle", "table")}))
    if failure != "no_spatula":
        events.append(
            ("TouchingSituation", 0.0, grasp_spatula[0], {"contact": ("spatula", "table")})
        )
        events.append(("GraspingSomething", *grasp_spatula, {"grasped": "spatula"}))
        events.append(("TouchingSituation", *slide, {"contact": ("spatula", "pancake_maker")}))
        if failure not in ("missed_pancake", "no_pour", "spatula_first"):  # no pancake yet
            under = (round(slide[0] + t(0.3, 0.8), 3), round(slide[1] + t(0.0, 0.5), 3))
            under_batter = {"contact": ("spatula", "batter"), "count": every}
            events.append(("TouchingSituation", *under, under_batter))
        events.append(
            ("TouchingSituation", grasp_spatula[1], end, {"contact": ("spatula", "table")})
        )
    events.sort(key=lambda event: (event[1], event[2], event[0]))
    return failure, events


def episode_turtle(
    scenario: str, episode_id: str, events: list[tuple[str, float, float, dict]]
) -> str:
    """The events.ttl of one episode."""
    base = f"vrlog:{scenario}_{episode_id}"
    end = max(event[2] for event in events)
    names: list[str] = []
    counts: dict[str, int] = {}
    body: list[str] = []
    for cls, start, stop, links in events:
        counts[cls] = counts.get(cls, 0) + 1
        name = f"{base}_{cls}_{counts[cls]}"
        names.append(name)
        prefix = "knowrob" if cls == "GraspingSomething" else "knowrob_sim"
        lines = [
            f"{name} a {prefix}:{cls} ;",
            f'    knowrob:startTime "{start!r}"^^xsd:double ;',
            f'    knowrob:endTime "{stop!r}"^^xsd:double',
        ]
        if "grasped" in links:
            lines[-1] += " ;"
            lines.append(f"    knowrob:objectActedOn {base}_{links['grasped']} ;")
            lines.append(f"    knowrob:performedBy {base}_hand")
        if "particles" in links:
            lines[-1] += " ;"
            lines.append(f"    knowrob:particleType {base}_{links['particles']} ;")
            lines.append(f"    knowrob:objectActedOn {base}_{links['source']}")
        if "contact" in links:
            first, second = links["contact"]
            lines[-1] += " ;"
            lines.append(f"    knowrob_sim:inContact {base}_{first}, {base}_{second}")
        if "count" in links:
            lines[-1] += " ;"
            lines.append(f"    vrdemo:particleCount {links['count']}")
        body.append("\n".join(lines) + " .\n")
    objects = [
        f'{base}_{model} a {cls} ;\n    vrdemo:modelName "{model}"'
        + (f" ;\n    vrdemo:particleCount {BATTER_PARTICLES}" if model == "batter" else "")
        + " .\n"
        for model, cls in MODELS.items()
    ]
    episode = (
        f"{base} a knowrob:RobotExperiment ;\n"
        f'    knowrob:startTime "0.0"^^xsd:double ;\n'
        f'    knowrob:endTime "{end!r}"^^xsd:double ;\n'
        f'    knowrob:taskContext "make a pancake" ;\n'
        f"    knowrob:subAction {', '.join(names)} .\n"
    )
    return "\n".join([PREFIXES, episode, *objects, *body])


def episode_meta(seed: int, index: int, failure: str | None, events: list) -> EpisodeMeta:
    """meta.json of a synthetic episode, in the recorder's schema: the fields a recording has
    (no world snapshot: the scene is not built from a world file), the outcome the events were
    drawn to show, and ``synthetic``."""
    episode_id = f"{index:06d}"
    end = max(event[2] for event in events)
    classes = Counter(
        ("knowrob:" if e[0] == "GraspingSomething" else "knowrob_sim:") + e[0] for e in events
    )
    return EpisodeMeta.model_validate(
        {
            "schema_version": SCHEMA_VERSION,
            "iri": f"http://vrdemo.org/kb/log#pancake_{episode_id}",
            "scenario": "pancake",
            "episode": episode_id,
            "index": index,
            "seed": seed * 1_000_003 + index,
            "base_seed": seed,
            "instruction": "make a pancake",
            "params": {},
            "models": {m: c for m, c in MODELS.items() if m != "batter"},
            "particle_groups": {"batter": {"class": MODELS["batter"], "count": BATTER_PARTICLES}},
            "vrdemo_version": __version__,
            "physics": {
                "dt": DT,
                "log_every_steps": 4,
                "log_rate_hz": 1 / (4 * DT),
                "detect_every_steps": 12,
                "detect_rate_hz": 1 / (12 * DT),
                "solver": {},
            },
            "detection": {},
            "steps": round(end / DT),
            "sim_seconds": end,
            "events": dict(sorted(classes.items())),
            "outcome": {"success": failure is None, "failure": failure},
            "demonstrator": {"kind": "scripted", "task": "pancake"},
            "synthetic": True,
        }
    )


def write_dataset(out: Path, episodes: int, seed: int = 7) -> list[Path]:
    """Write a synthetic dataset of ``episodes`` pancake episodes to ``out`` (replacing what
    is there); returns the episode folders. dataset.json is written last, so that a folder
    with one holds every episode (see :func:`ensure_dataset`)."""
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    layout = Layout(out)
    (out / "ontology.ttl").write_text(ONTOLOGY)
    folders = []
    for index in range(episodes):
        episode_id = f"{index:06d}"
        failure, events = episode_plan(seed, index)
        folder = layout.episode_dir("pancake", episode_id)
        folder.mkdir(parents=True)
        (folder / EVENTS_FILE).write_text(episode_turtle("pancake", episode_id, events))
        (folder / META_FILE).write_text(dump(episode_meta(seed, index, failure, events)))
        folders.append(folder)
    info = DatasetInfo.model_validate(
        {
            "name": f"synthetic-pancake-{episodes}",
            "schema_version": SCHEMA_VERSION,
            "vrdemo_version": __version__,
            "scenarios": ["pancake"],
            "synthetic": True,
            "seed": seed,
            "episodes": episodes,
            "generator": generator(),
        }
    )
    layout.info_path.write_text(dump(info))
    return folders


def ensure_dataset(out: Path, episodes: int, seed: int = 7) -> bool:
    """Keep ``out`` when it already holds what ``write_dataset(out, episodes, seed)`` writes
    (its dataset.json, written last, names this generator, the seed and the number of
    episodes, and the episodes are all there), else write it. True when it was kept: the
    same seed gives the same files, so a long benchmark need not write 50,000 episodes again."""
    try:
        info = json.loads(Layout(out).info_path.read_text())
        kept = (info.get("generator"), info.get("seed"), info.get("episodes")) == (
            generator(),
            seed,
            episodes,
        ) and sum(1 for _ in (out / "scenario=pancake").iterdir()) == episodes
    except (OSError, ValueError):
        kept = False
    if not kept:
        write_dataset(out, episodes, seed)
    return kept


def generator() -> str:
    """What the files depend on, hashed: the code and constants that draw and write them, and
    the vrdemo version and schema that meta.json names (a kept dataset must be this one's)."""
    parts = [inspect.getsource(f) for f in (episode_plan, episode_turtle, episode_meta)]
    parts.append(inspect.getsource(write_dataset))
    constants = (FAILURES, SUCCESS_SHARE, DT, BATTER_PARTICLES, SPILLED_PARTICLES, MODELS)
    parts += [PREFIXES, ONTOLOGY, repr(constants), __version__, str(SCHEMA_VERSION)]
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("out", type=Path)
    parser.add_argument("-n", "--episodes", type=int, default=100)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    kept = ensure_dataset(args.out, args.episodes, args.seed)
    print(f"{args.episodes} episodes in {args.out}" + (" (kept: already there)" if kept else ""))


if __name__ == "__main__":
    main()
