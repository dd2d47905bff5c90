"""Export speed: frames per second and MB written, against reading the same source files.

    python bench/export.py --data /tmp/export-data [--scenario pancake] [--repeat 3]

A LeRobot dataset holds one scenario, so every export and the peer read one: --scenario, or
the dataset's first (by name) when it holds several. Each export (lerobot, triples .nt,
events) runs in a fresh process (so its peak memory, ru_maxrss, is its own), --repeat times;
the best run counts. The peer, measured in the same run, reads every episode's frames.parquet
and particles.parquet whole with pyarrow: the least
a LeRobot export must do. The ratio says how many times that read the export costs.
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
from vrdemo.kb.raw import discover_episodes
started = time.perf_counter()
for e in discover_episodes(Path(sys.argv[1])).values():
    if e.scenario == sys.argv[2]:
        pq.read_table(e.frames); pq.read_table(e.particles)
print(time.perf_counter() - started, 0, 0, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""

EXPORT = """
import resource, sys, time
from pathlib import Path
from vrdemo.export import export_events, export_lerobot, export_triples
kind, data, out, scenario = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3]), sys.argv[4]
run = {"lerobot": export_lerobot, "triples": export_triples, "events": export_events}[kind]
started = time.perf_counter()
summary = run(data, out, scenario=scenario, force=True)
seconds = time.perf_counter() - started
rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
print(seconds, summary.bytes_written, summary.frames, rss)
"""


def child(code: str, *args: str) -> tuple[float, int, int, float]:
    """Run ``code`` in a fresh interpreter: seconds, bytes written, frames, peak RSS (MB)."""
    done = subprocess.run(
        [sys.executable, "-c", code, *args], check=True, capture_output=True, text=True
    )
    seconds, written, frames, rss_kb = done.stdout.split()
    return float(seconds), int(written), int(frames), int(rss_kb) / 1024


def scenarios(data: Path) -> list[str]:
    from vrdemo.kb.raw import discover_episodes

    return sorted({e.scenario for e in discover_episodes(data).values()})


def source_size(data: Path, scenario: str) -> tuple[int, float]:
    """Episodes of the scenario, and MB of their frame and particle files."""
    from vrdemo.kb.raw import discover_episodes

    episodes = [e for e in discover_episodes(data).values() if e.scenario == scenario]
    size = sum(e.frames.stat().st_size + e.particles.stat().st_size for e in episodes)
    return len(episodes), size / 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, required=True, help="a recorded dataset")
    parser.add_argument("--scenario", help="default: the dataset's first scenario")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    scenario = args.scenario or scenarios(args.data)[0]
    episodes, source_mb = source_size(args.data, scenario)
    peers = [child(PEER, str(args.data), scenario) for _ in range(args.repeat)]
    peer = min(p[0] for p in peers)
    print(
        f"dataset {args.data}, scenario {scenario}: {episodes} episodes, "
        f"{source_mb:.1f} MB of frames and particles"
    )
    print(
        f"peer: pyarrow reads every frames and particles file: {peer:.2f} s, "
        f"peak RSS {max(p[3] for p in peers):.0f} MB"
    )
    print(
        f"{'export':<8} {'seconds':>8} {'frames/s':>9} {'MB out':>7} {'MB/s':>6} "
        f"{'x peer':>7} {'peak RSS MB':>12}"
    )
    rows: dict[str, dict[str, float]] = {}
    frames = 0
    with tempfile.TemporaryDirectory(dir=args.data.parent) as work:
        for kind, name in (("lerobot", "lr"), ("triples", "t.nt"), ("events", "e.parquet")):
            out = str(Path(work) / name)
            runs = [child(EXPORT, kind, str(args.data), out, scenario) for _ in range(args.repeat)]
            seconds, written, count, _ = min(runs)
            frames = count or frames
            peak = max(r[3] for r in runs)
            rows[kind] = {"s": seconds, "mb": written / 1e6, "rss_mb": peak}
            rate = f"{frames / seconds:>9.0f}" if kind == "lerobot" else f"{'':>9}"
            print(
                f"{kind:<8} {seconds:>8.2f} {rate} {written / 1e6:>7.1f} "
                f"{written / 1e6 / seconds:>6.1f} {seconds / peer:>7.2f} {peak:>12.0f}"
            )
    summary = {"scenario": scenario, "episodes": episodes, "frames": frames, "peer_s": peer}
    print(json.dumps(summary | rows))


if __name__ == "__main__":
    main()
