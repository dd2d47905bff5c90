"""Opening a dataset: what vrdemo.dataset's one listing costs at 5,000 and 50,000 episodes.

    python bench/open.py [--episodes 5000 50000] [--work DIR] [--before TREE]

For each size, writes (once, kept in --work) a pancake dataset of schema 3 whose episodes hold
the five files: a meta.json as the recorder writes it (the resolved pancake world inside,
about 22 kB), the event graph of bench/synthetic.py, and empty Parquet files (opening a
dataset lists them, it does not read them). Then measures, each in a fresh process, the best
of three (warm page cache; imports excluded):

- listing: ``os.scandir`` of the root, of each scenario folder and of each episode folder,
  the names any discovery must see: the peer, against which the others are given as ratios;
- Dataset.open: dataset.json read and checked, episode folders found by the layout's rule,
  each checked to hold exactly its five files (what ``KnowledgeBase.open`` and every command
  that reads a dataset pay before anything else);
- discover: the event-graph files ``load_experiments`` reads (vrdemo.kb.sources.discover);
- every meta.json: ``Episode.meta`` of every episode (read, migrated, validated), what a
  command pays that needs all of them (``vrdemo info``, the exports);
- json.loads: every meta.json read with ``json.loads`` alone, the floor of the line above;
- KnowledgeBase.open: a cached open of the knowledge base (the triple cache built by a first
  open when the dataset is written): the dataset opened, every events.ttl's size compared
  with its stamp, the cache read, every graph checked to describe its episode;
- events' stamps: every events.ttl's size compared with its stamp (a ``stat`` each, the
  sizes as Dataset.open read them), the part of KnowledgeBase.open that checks them;
- heads, heads and tails: each meta.json's first 64 bytes read (what Dataset.open read of it
  before it took the stamps' sizes), and the version checked and the sizes taken from its
  first and last bytes (what it reads now);
- with ``--before TREE`` (a checkout of vrdemo before vrdemo.dataset, e.g. ``git archive
  234ada3``): that tree's ``RawStore.open``, which read every meta.json to find the episodes,
  and its ``discover``;
- with ``--against TREE`` (another checkout of vrdemo, e.g. ``git archive`` of main before a
  change): that tree's Dataset.open and KnowledgeBase.open, in the same run.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from synthetic import episode_plan, episode_turtle  # bench scripts are not a package

ROOT = Path(__file__).resolve().parents[1]
MEASURES = (
    "listing",
    "Dataset.open",
    "discover",
    "every meta.json",
    "json.loads",
    "KnowledgeBase.open",
    "events' stamps",
    "heads",
    "heads and tails",
)
AGAINST = ("Dataset.open", "KnowledgeBase.open")


def write_dataset(out: Path, episodes: int) -> None:
    """A schema-3 pancake dataset of ``episodes`` episodes (skipped when already there)."""
    from vrdemo import __version__
    from vrdemo.dataset import EPISODE_FILES, SCHEMA_VERSION, DatasetInfo, Layout, dump
    from vrdemo.dataset.layout import EVENTS_FILE, META_FILE
    from vrdemo.dataset.stamps import STAMPED_FILES, file_sha256

    layout = Layout(out)
    if layout.info_path.is_file():
        return
    template = json.loads(sample_meta())
    temp = out.with_name(out.name + ".writing")
    layout = Layout(temp)
    temp.mkdir(parents=True)
    for index in range(episodes):
        episode_id = f"{index:06d}"
        folder = layout.episode_dir("pancake", episode_id)
        folder.mkdir(parents=True)
        (folder / EVENTS_FILE).write_text(
            episode_turtle("pancake", episode_id, episode_plan(7, index)[1])
        )
        for name in set(EPISODE_FILES) - {META_FILE, EVENTS_FILE}:
            (folder / name).write_bytes(b"")
        meta = template | {
            "iri": f"http://vrdemo.org/kb/log#pancake_{episode_id}",
            "episode": episode_id,
            "index": index,
            "files": {  # the stamps of these files, written last as the recorder does
                name: {"size": (folder / name).stat().st_size, "sha256": file_sha256(folder / name)}
                for name in STAMPED_FILES
            },
        }
        meta.pop("meta_sha256", None)
        (folder / META_FILE).write_text(json.dumps(meta, indent=2) + "\n")
    info = DatasetInfo(
        name=out.name,
        schema_version=SCHEMA_VERSION,
        vrdemo_version=__version__,
        scenarios=["pancake"],
    )
    layout.info_path.write_text(dump(info))
    os.rename(temp, out)
    measure("KnowledgeBase.open", out)  # the triple cache, which every later open reads


def sample_meta() -> str:
    """A meta.json as the recorder writes it: data/sample's first pancake episode with the
    fields of schema 3 (its world: worlds/pancake.yaml resolved)."""
    from vrdemo.dataset import EpisodeMeta, dump, world_digest
    from vrdemo.sim.spec import load_world_spec

    meta = json.loads((ROOT / "data/sample/scenario=pancake/episode=000000/meta.json").read_text())
    world = load_world_spec(ROOT / "worlds/pancake.yaml").model_dump(mode="json", by_alias=True)
    meta |= {
        "schema_version": 3,
        "demonstrator": {"kind": "scripted", "task": "pancake"},
        "world": world,
        "world_sha256": world_digest(world),
    }
    return dump(EpisodeMeta.model_validate(meta))


def measure(what: str, dataset: Path) -> float:
    """Seconds of one measurement, in this process."""
    from vrdemo.dataset import Dataset
    from vrdemo.kb.sources import discover

    began = time.perf_counter()
    if what == "listing":
        for scenario in os.scandir(dataset):
            if scenario.is_dir() and not scenario.name.startswith("."):
                for episode in os.scandir(scenario.path):
                    with os.scandir(episode.path) as entries:
                        list(entries)
    elif what == "Dataset.open":
        Dataset.open(dataset)
    elif what == "discover":
        discover(dataset)
    elif what == "events' stamps":  # what KnowledgeBase.open adds: a stat an events.ttl
        from vrdemo.dataset.layout import EVENTS_FILE
        from vrdemo.dataset.stamps import check_episode_files

        episodes = Dataset.open(dataset).episodes.values()
        began = time.perf_counter()
        check_episode_files(episodes, EVENTS_FILE)
    elif what in ("heads", "heads and tails"):  # what Dataset.open read of each meta.json
        from vrdemo.dataset.models import check_version  # before this change, and now

        paths = [e.meta_path for e in Dataset.open(dataset).episodes.values()]
        began = time.perf_counter()
        for path in paths:
            if what == "heads":
                with open(path, "rb") as file:
                    file.read(64)
            else:
                check_version(path, 3)
    elif what == "KnowledgeBase.open":
        from vrdemo.kb import KnowledgeBase

        KnowledgeBase.open(dataset)
    elif what == "every meta.json":
        episodes = Dataset.open(dataset).episodes.values()
        began = time.perf_counter()
        for episode in episodes:
            episode.meta  # noqa: B018 (read on first use)
    elif what == "json.loads":
        paths = [e.meta_path for e in Dataset.open(dataset).episodes.values()]
        began = time.perf_counter()
        for path in paths:
            json.loads(path.read_text(encoding="utf-8"))
    else:
        raise SystemExit(f"unknown measure {what!r}")
    return time.perf_counter() - began


BEFORE = """
import sys, time
from pathlib import Path
from vrdemo.kb.raw import RawStore
from vrdemo.kb.sources import discover
began = time.perf_counter()
(RawStore.open if sys.argv[1] == "RawStore.open" else discover)(Path(sys.argv[2]))
print(time.perf_counter() - began)
"""
BEFORE_MEASURES = ("RawStore.open", "discover")


def best_of(runs: int, command: list[str], env: dict[str, str] | None = None) -> float:
    times = []
    for _ in range(runs):
        out = subprocess.run(command, check=True, capture_output=True, text=True, env=env)
        times.append(float(out.stdout.strip().splitlines()[-1]))
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--episodes", type=int, nargs="+", default=[5000, 50000])
    parser.add_argument("--work", type=Path, default=Path("/tmp/vrdemo-bench-open"))
    parser.add_argument("--before", type=Path, help="a vrdemo tree to measure RawStore.open of")
    parser.add_argument("--against", type=Path, help="a vrdemo tree to measure the opens of")
    parser.add_argument("--measure", nargs=2, metavar=("WHAT", "DATASET"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        print(measure(args.measure[0], Path(args.measure[1])))
        return
    before = [f"before: {what}" for what in BEFORE_MEASURES] if args.before else []
    against = [f"{args.against.name}: {what}" for what in AGAINST] if args.against else []
    header = ["episodes", *MEASURES, *before, *against]
    print(f"load: {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; best of 3, warm cache\n")
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for count in args.episodes:
        dataset = args.work / f"open-{count}"
        write_dataset(dataset, count)
        seconds = {
            what: best_of(3, [sys.executable, __file__, "--measure", what, str(dataset)])
            for what in MEASURES
        }
        if args.before:
            env = os.environ | {"PYTHONPATH": str(args.before)}
            for what in BEFORE_MEASURES:
                command = [sys.executable, "-c", BEFORE, what, str(dataset)]
                seconds[f"before: {what}"] = best_of(3, command, env)
        if args.against:  # this script's measures, run with the other tree's vrdemo
            env = os.environ | {"PYTHONPATH": str(args.against)}
            for what in AGAINST:
                command = [sys.executable, __file__, "--measure", what, str(dataset)]
                seconds[f"{args.against.name}: {what}"] = best_of(3, command, env)
        peer = seconds["listing"]
        cells = [f"{count:,}"] + [
            f"{s:.3f} s" if what == "listing" else f"{s:.3f} s ({s / peer:.1f}×)"
            for what, s in seconds.items()
        ]
        print("| " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
