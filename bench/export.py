"""Export speed: frames per second and MB written, against reading the same source files.

    python bench/export.py --data data/sample [--scenario pancake] [--repeat 3]
        [--camera-episodes 2] [--camera-size 320x240]

A LeRobot dataset holds one scenario, so every export and the peer read one: --scenario, or
the dataset's first (by name) when it holds several. Each export (lerobot, robomimic, neem,
triples .nt, events) runs in a fresh process (so its peak memory, ru_maxrss, is its own),
--repeat times; the run with the least CPU time counts (its own and its children's: the
machine is shared, and CPU time drifts less with the others' load than wall time, which is
printed beside it). The peer, measured in the same run, reads every
episode's frames.parquet and particles.parquet whole with pyarrow: the least a frame export
must do. The ratio says how many times that read the export costs.

Cameras cost per frame drawn, so they are measured on the first --camera-episodes episodes
of the scenario (both cameras, --camera-size each): the LeRobot export with --cameras, the
same export without (its peer: the ratio is what the cameras add), and the drawing alone
(vrdemo.export.cameras.EpisodeScene, no encoding), so that drawing and encoding part.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

PEER = """
import resource, sys, time, pyarrow.parquet as pq
from pathlib import Path
from vrdemo.dataset import Dataset
started, cpu0 = time.perf_counter(), time.process_time()
for e in Dataset.open(Path(sys.argv[1])).episodes.values():
    if e.scenario == sys.argv[2]:
        pq.read_table(e.frames); pq.read_table(e.particles)
seconds, cpu_seconds = time.perf_counter() - started, time.process_time() - cpu0
print(seconds, cpu_seconds, 0, 0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""

EXPORT = """
import json, resource, sys, time
from pathlib import Path
from vrdemo.export import (
    export_events, export_lerobot, export_neem, export_robomimic, export_triples,
)
kind, data, out, scenario = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), sys.argv[4]
options = json.loads(sys.argv[5]) if len(sys.argv) > 5 else {}
run = {
    "lerobot": export_lerobot, "robomimic": export_robomimic, "neem": export_neem,
    "triples": export_triples, "events": export_events,
}[kind.split("+")[0]]
def cpu():
    usage = [resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]
    return sum(u.ru_utime + u.ru_stime for u in usage)
started, cpu0 = time.perf_counter(), cpu()
summary = run(data, out, scenario=scenario, force=True, **options)
seconds, cpu_seconds = time.perf_counter() - started, cpu() - cpu0
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(seconds, cpu_seconds, summary.bytes_written, summary.frames or summary.rows, rss)
"""

DRAW = """
import resource, sys, time
from pathlib import Path
from vrdemo.export.cameras import EpisodeScene, parse_cameras
from vrdemo.viz.bodies import episode_world
from vrdemo.export.frames import episode_frames, plan_frames
data, scenario, ids, size = Path(sys.argv[1]), sys.argv[2], sys.argv[3].split(","), sys.argv[4]
plan = plan_frames(data, scenario, ids)
cameras = parse_cameras([f"scene:{size}", f"hand:{size}"])
seconds = cpu_seconds = frames = 0
for episode in plan.episodes:
    scene_frames = episode_frames(episode, plan.layout, plan.every)
    started, cpu0 = time.perf_counter(), time.process_time()
    scene = EpisodeScene(episode_world(episode), plan.layout, cameras)
    for k in range(len(scene_frames)):
        scene.draw(scene_frames, k)
    scene.close()
    seconds += time.perf_counter() - started
    cpu_seconds += time.process_time() - cpu0
    frames += len(scene_frames)
print(seconds, cpu_seconds, 0, frames, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""

OUTS = {
    "lerobot": "lr",
    "robomimic": "r.hdf5",
    "neem": "neems",
    "triples": "t.nt",
    "events": "e.parquet",
}


Run = tuple[float, float, int, int, float]


def child(code: str, *args: str) -> Run:
    """Run ``code`` in a fresh interpreter: wall seconds, CPU seconds (its own and its
    children's: ffmpeg encodes in a child), bytes written, frames (or triples, or events),
    peak RSS (MB)."""
    done = subprocess.run(
        [sys.executable, "-c", code, *args], check=True, capture_output=True, text=True
    )
    seconds, cpu_seconds, written, count, rss_kb = done.stdout.split()
    return float(seconds), float(cpu_seconds), int(written), int(count), int(rss_kb) / 1024


def best(code: str, repeat: int, *args: str) -> Run:
    """The fastest of ``repeat`` runs (by CPU time, which the machine's other load disturbs
    less than wall time), with the largest peak memory of them."""
    runs = [child(code, *args) for _ in range(repeat)]
    fastest = min(runs, key=lambda r: r[1])
    return (*fastest[:4], max(r[4] for r in runs))


def episodes_of(data: Path, scenario: str) -> list[str]:
    from vrdemo.dataset import Dataset

    return sorted(e.id for e in Dataset.open(data).episodes.values() if e.scenario == scenario)


def source_size(data: Path, scenario: str) -> tuple[int, float]:
    """Episodes of the scenario, and MB of their frame and particle files."""
    from vrdemo.dataset import Dataset

    episodes = [e for e in Dataset.open(data).episodes.values() if e.scenario == scenario]
    size = sum(e.frames.stat().st_size + e.particles.stat().st_size for e in episodes)
    return len(episodes), size / 1e6


def row(name: str, run: Run, peer: Run, unit: str = "") -> str:
    """Rates and the ratio by CPU time; wall time beside it."""
    seconds, cpu_seconds, written, count, peak = run
    rate = f"{count / cpu_seconds:>9.0f}" if count and cpu_seconds else f"{'':>9}"
    mb = written / 1e6
    return (
        f"{name:<16} {cpu_seconds:>8.2f} {seconds:>8.2f} {rate} {unit:<8} {mb:>7.1f} "
        f"{cpu_seconds / peer[1]:>7.2f} {peak:>12.0f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="a recorded dataset")
    parser.add_argument("--scenario", help="default: the dataset's first scenario")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--camera-episodes", type=int, default=2)
    parser.add_argument("--camera-size", default="320x240")
    args = parser.parse_args()
    from vrdemo.dataset import Dataset

    scenario = (
        args.scenario or sorted({e.scenario for e in Dataset.open(args.data).episodes.values()})[0]
    )
    episodes, source_mb = source_size(args.data, scenario)
    peer = best(PEER, args.repeat, str(args.data), scenario)
    print(
        f"dataset {args.data}, scenario {scenario}: {episodes} episodes, "
        f"{source_mb:.1f} MB of frames and particles"
    )
    print(
        f"peer: pyarrow reads every frames and particles file: {peer[1]:.2f} s CPU "
        f"({peer[0]:.2f} s wall), peak RSS {peer[4]:.0f} MB"
    )
    header = (
        f"{'export':<16} {'CPU s':>8} {'wall s':>8} {'rate/s':>9} {'of':<8} {'MB out':>7} "
        f"{'x peer':>7} {'peak RSS MB':>12}"
    )
    print(header)
    results: dict[str, dict[str, float]] = {}
    units = {
        "lerobot": "frames",
        "robomimic": "frames",
        "neem": "triples",
        "triples": "triples",
        "events": "events",
    }
    with tempfile.TemporaryDirectory(dir=args.data.resolve().parent) as work:
        for kind, name in OUTS.items():
            out = str(Path(work) / name)
            run = best(EXPORT, args.repeat, kind, str(args.data), out, scenario)
            print(row(kind, run, peer, units[kind]))
            results[kind] = {
                "wall_s": run[0],
                "cpu_s": run[1],
                "count": run[3],
                "mb": run[2] / 1e6,
                "rss_mb": run[4],
            }
        ids = episodes_of(args.data, scenario)[: args.camera_episodes]
        size = args.camera_size
        chosen = json.dumps({"episodes": ids})
        filmed = json.dumps({"episodes": ids, "cameras": [f"scene:{size}", f"hand:{size}"]})
        out = str(Path(work) / "cams")
        plain = best(EXPORT, args.repeat, "lerobot", str(args.data), out, scenario, chosen)
        cams = best(EXPORT, args.repeat, "lerobot+cams", str(args.data), out, scenario, filmed)
        drawn = best(DRAW, args.repeat, str(args.data), scenario, ",".join(ids), size)
    print(
        f"cameras (scene and hand, {size} each) on episodes {', '.join(ids)}: "
        f"ratios against the same export without cameras"
    )
    print(header.replace("x peer", "x plain"))
    print(row("lerobot", plain, plain, "frames"))
    print(row("lerobot+cameras", cams, plain, "frames"))
    print(row("drawing only", drawn, plain, "frames"))
    results["cameras"] = {
        "episodes": len(ids),
        "frames": cams[3],
        "plain_cpu_s": plain[1],
        "cameras_cpu_s": cams[1],
        "drawing_cpu_s": drawn[1],
        "cameras_wall_s": cams[0],
        "frames_per_cpu_s": cams[3] / cams[1],
        "mb": cams[2] / 1e6,
        "rss_mb": cams[4],
    }
    summary = {"scenario": scenario, "episodes": episodes, "peer_cpu_s": peer[1]}
    print(json.dumps(summary | results))


if __name__ == "__main__":
    main()
