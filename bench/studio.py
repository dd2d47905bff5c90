"""The studio and explanations: how fast an episode is drawn, how fast it plays, and what an
explanation costs against the query it explains.

    python bench/studio.py [--data data/sample] [--repeat 3] [--play-seconds 5]
                           [--only browser|play|explain]

Table 1, choosing an episode (headless Chromium, Playwright, the studio served in this
process): the time from the click on an episode's row to its first drawn frame (the page's
own clock: ``studio.stats.firstFrameMs``, the three requests, decoding, drawing), the first
time (the server reads the Parquet files) and again (its replay cache), for every episode;
the peer is reading the same episode's frames and particles with pyarrow in this process.

Table 2, playing: frames shown per second while the replay plays (goal: the recorded 30),
against the browser's own animation-frame rate on the same page (its ceiling here: headless,
software WebGL), in the studio's window with its adaptive drawing scale (as it ships), in the
same window at full resolution only, and in a small window; each arm ``--repeat`` times, the
arms in turn. And what a frame costs, steadier than any rate on a shared machine: the CPU time
Chromium's page (renderer) and GPU process (SwiftShader's WebGL, compositing) spent per frame
drawn, from /proc.

Table 3, explanations: ``kb.explain(goal)`` against ``kb.ask(goal)`` of the same goal in the
same process, the best of ``--repeat`` each (wall clock and the process's CPU time), for
every episode's success goal of the shipped rules and for each rule file's ``?-`` query;
and the two commands, ``vrdemo why`` against
``vrdemo query --goal``, for rules/pancake.dl's failed episode 4 (each in a fresh process).
Goal: ``why`` within 3 times its query.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tests"))


def load() -> str:
    one, five, _ = os.getloadavg()
    return f"load average {one:.1f} (1 min), {five:.1f} (5 min) on {os.cpu_count()} CPUs"


def table(title: str, header: list[str], rows: list[list[str]]) -> None:
    print(f"\n{title}")
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(header)]
    print("  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths, strict=True)))


# -- the browser ------------------------------------------------------------------------------
def bench_browser(data: Path, play_seconds: float, repeat: int, choosing: bool = True) -> None:
    from browser import CHROMIUM, CHROMIUM_ARGS
    from playwright.sync_api import sync_playwright

    from vrdemo.studio import create_studio_app
    from vrdemo.web.server import WebServer

    app = create_studio_app(data, REPO / "rules")
    studio = app.state.studio
    with WebServer(app, port=0) as server, sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        page = browser.new_page(viewport={"width": 1400, "height": 860})
        page.goto(server.url)
        page.wait_for_function("window.studio && window.studio.ready", timeout=60_000)
        page.wait_for_function("studio.stats.firstFrameMs !== null", timeout=60_000)
        keys = list(studio.data.episodes)
        if choosing:
            bench_choosing(page, studio, keys)
        page.close()
        key = keys[0]
        seconds = min(play_seconds, studio.data.episode(key).meta.sim_seconds - 1)
        bench_play(browser, server.url, key, seconds, repeat)
        browser.close()


def bench_choosing(page: Any, studio: Any, keys: list[str]) -> None:
    """Table 1: every episode chosen twice, from its files and from the server's cache."""
    import pyarrow.parquet as pq

    rows = []
    studio.replays.clear()  # the page's start drew the first: measure all from cold
    for key in keys:
        shown = []
        for _ in range(2):  # first: read from the files; then: the server's cache
            page.evaluate("studio.state.selected = null")
            page.click(f"#episode-table tr[data-key='{key}']")
            page.wait_for_function(
                f"studio.state.selected === '{key}' && studio.stats.firstFrameMs !== null",
                timeout=60_000,
            )
            shown.append(page.evaluate("studio.stats.firstFrameMs"))
        episode = studio.data.episode(key)
        start = time.perf_counter()
        pq.read_table(episode.frames)
        pq.read_table(episode.particles)
        read_ms = 1000 * (time.perf_counter() - start)
        rows.append(
            [
                key,
                f"{shown[0]:.0f}",
                f"{shown[1]:.0f}",
                f"{read_ms:.0f}",
                f"{shown[0] / read_ms:.1f}",
            ]
        )
    table(
        f"choosing an episode: click to first drawn frame (ms); {load()}",
        ["episode", "first", "again", "pyarrow read (peer)", "first/peer"],
        rows,
    )
    firsts = [float(r[1]) for r in rows]
    print(f"first: median {statistics.median(firsts):.0f} ms, max {max(firsts):.0f} ms")


PLAY = """async (seconds) => {
    let ticks = 0;
    const count = () => {
        ticks += 1;
        if (studio.state.playing) requestAnimationFrame(count);
    };
    studio.seek(0);
    const drawn = studio.view.stats.drawn;
    studio.play();
    requestAnimationFrame(count);
    const start = performance.now();
    await new Promise((done) => setTimeout(done, seconds * 1000));
    const elapsed = (performance.now() - start) / 1000;
    const shown = studio.stats.played;
    const scale = studio.stats.scale;
    const frames = studio.view.stats.drawn - drawn;
    studio.pause();
    return [shown / elapsed, frames / elapsed, ticks / elapsed, scale, frames];
}"""
"""Play for a while; frames shown (the replay's), drawn (WorldView's) and animation frames
(the browser's) per second, the drawing scale at the end and the frames drawn."""

PLAY_ARMS = [  # (viewport, the studio's adaptive drawing scale on)
    ((1400, 860), True),
    ((1400, 860), False),
    ((700, 420), True),
]


def browser_cpu() -> dict[str, float] | None:
    """CPU seconds used so far by this process's Chromium processes, by kind (``renderer``:
    the page; ``gpu-process``: WebGL, which SwiftShader runs on its own threads, and the
    compositing of the page), from /proc; None where there is no /proc."""
    proc = Path("/proc")
    if not (proc / "self" / "stat").exists():
        return None
    parents: dict[int, list[int]] = {}
    for entry in proc.iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text()
            except OSError:
                continue
            parent = int(stat[stat.rindex(")") + 2 :].split()[1])
            parents.setdefault(parent, []).append(int(entry.name))
    used: dict[str, float] = {}
    todo = list(parents.get(os.getpid(), []))
    tick = os.sysconf("SC_CLK_TCK")
    while todo:
        pid = todo.pop()
        todo += parents.get(pid, [])
        try:
            # Chromium rewrites its children's command lines into one string with spaces.
            args = (proc / str(pid) / "cmdline").read_text().replace("\0", " ").split()
            fields = (proc / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if not args or "chrom" not in Path(args[0]).name:
            continue
        kind = next((a.split("=", 1)[1] for a in args if a.startswith("--type=")), "browser")
        used[kind] = used.get(kind, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    return used


def bench_play(browser: Any, url: str, key: str, seconds: float, repeat: int) -> None:
    """Table 2: each arm ``repeat`` times, in turn (the load drifts); frames per second of
    wall time, and the CPU time Chromium spent per frame drawn (steadier than any rate on a
    shared machine: it says what 30 frames a second cost)."""
    runs: dict[int, list[dict[str, Any]]] = {i: [] for i in range(len(PLAY_ARMS))}
    for _ in range(repeat):
        for arm, ((width, height), adaptive) in enumerate(PLAY_ARMS):
            page = browser.new_page(viewport={"width": width, "height": height})
            page.goto(url)
            page.wait_for_function(
                "window.studio && window.studio.ready && studio.stats.firstFrameMs !== null",
                timeout=60_000,
            )
            page.evaluate(f"studio.state.adaptive = {str(adaptive).lower()}")
            before = browser_cpu()
            shown, drawn, ticks, scale, frames = page.evaluate(PLAY, seconds)
            after = browser_cpu()
            page.wait_for_function("studio.stats.scale === 1")
            canvas = page.evaluate("[studio.view.canvas.width, studio.view.canvas.height]")
            cpu = None
            if before is not None and after is not None and frames:
                cpu = {k: 1000 * (after[k] - before.get(k, 0.0)) / frames for k in after}
            runs[arm].append(
                {
                    "shown": shown,
                    "drawn": drawn,
                    "ticks": ticks,
                    "scale": scale,
                    "canvas": canvas,
                    "cpu": cpu,
                }
            )
            page.close()
    rows = []
    for arm, ((width, height), adaptive) in enumerate(PLAY_ARMS):
        got = runs[arm]

        def spread(name: str, got: list[dict[str, Any]] = got) -> str:
            values = sorted(run[name] for run in got)
            middle = statistics.median(values)
            return (
                f"{middle:.1f}"
                if len(values) == 1
                else f"{middle:.1f} ({values[0]:.1f}-{values[-1]:.1f})"
            )

        cpus = [run["cpu"] for run in got if run["cpu"]]
        page_ms = statistics.median(c.get("renderer", 0.0) for c in cpus) if cpus else None
        gpu_ms = statistics.median(c.get("gpu-process", 0.0) for c in cpus) if cpus else None
        canvas = got[0]["canvas"]
        rows.append(
            [
                f"{width}x{height}",
                "adaptive" if adaptive else "full only",
                f"{canvas[0]}x{canvas[1]}",
                ",".join(f"{run['scale']:g}" for run in got),
                spread("shown"),
                spread("drawn"),
                spread("ticks"),
                f"{statistics.median(run['shown'] for run in got) / 30:.2f}",
                "-" if page_ms is None else f"{page_ms:.1f}",
                "-" if gpu_ms is None else f"{gpu_ms:.1f}",
            ]
        )
    table(
        f"playing {key} for {seconds:g} s, {repeat} runs of each (median (range)); {load()}",
        [
            "window",
            "drawing",
            "canvas (paused)",
            "scale at the end",
            "frames shown/s",
            "frames drawn/s",
            "animation frames/s (peer)",
            "shown/30",
            "CPU ms/frame: page",
            "GPU process",
        ],
        rows,
    )


# -- explanations -----------------------------------------------------------------------------
def best(function: Any, repeat: int, least: float = 0.5) -> tuple[float, float]:
    """The fastest of at least ``repeat`` runs, and of as many as fill ``least`` seconds (a
    query of 2 ms is timed some 250 times: the machine is shared, its noise is in ms): the
    wall-clock time and the process's CPU time (less noisy when the machine's other work
    takes the CPUs from it; DuckDB's threads count in it too)."""
    walls: list[float] = []
    cpus: list[float] = []
    while len(walls) < repeat or sum(walls) < least:
        start, cpu = time.perf_counter(), time.process_time()
        function()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus)


def bench_explain(data: Path, repeat: int) -> None:
    from vrdemo.kb import KnowledgeBase

    rows = []
    ratios: list[float] = []
    cpu_ratios: list[float] = []
    for scenario in ("pancake", "pizza"):
        kb = KnowledgeBase.open(data)
        kb.consult(REPO / "rules" / f"{scenario}.dl")
        goals = [
            f"{scenario}_success('{e.iri}')" for e in kb.episodes.values() if e.scenario == scenario
        ]
        goals += [q.text for q in kb.program.queries]
        for goal in goals:
            kb.ask(goal)  # warm: the DuckDB connection, the files' pages
            ask, ask_cpu = best(lambda g=goal, kb=kb: kb.ask(g), repeat)
            why, why_cpu = best(lambda g=goal, kb=kb: kb.explain(g), repeat)
            holds = kb.explain(goal).holds
            ratios.append(why / ask)
            cpu_ratios.append(why_cpu / ask_cpu)
            shown = goal if len(goal) < 60 else goal[:57] + "..."
            rows.append(
                [
                    shown.replace("http://vrdemo.org/kb/log#", "vrlog:"),
                    "holds" if holds else "fails",
                    f"{1000 * ask:.1f}",
                    f"{1000 * why:.1f}",
                    f"{why / ask:.2f}",
                    f"{1000 * ask_cpu:.1f}",
                    f"{1000 * why_cpu:.1f}",
                    f"{why_cpu / ask_cpu:.2f}",
                ]
            )
    table(
        f"explanations in one process: best of at least {repeat} (ms); {load()}",
        ["goal", "", "kb.ask (peer)", "kb.explain", "ratio", "ask CPU", "explain CPU", "ratio"],
        rows,
    )
    for name, found in (("wall clock", ratios), ("CPU time", cpu_ratios)):
        print(
            f"explain/ask, {name}: median {statistics.median(found):.2f}, max {max(found):.2f},"
            f" above 3: {sum(r > 3 for r in found)} of {len(found)}"
        )
    goal = "pancake_success(vrlog:pancake_000004)"
    rules = str(REPO / "rules" / "pancake.dl")
    commands = {
        "vrdemo query --goal (peer)": ["query", rules, "--data", str(data), "--goal", goal],
        "vrdemo why": ["why", rules, goal, "--data", str(data)],
    }
    timed = {}
    for name, args in commands.items():
        runs = []
        for _ in range(repeat):
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "vrdemo", *args], check=True, capture_output=True)
            runs.append(time.perf_counter() - start)
        timed[name] = min(runs)
    peer = timed["vrdemo query --goal (peer)"]
    table(
        f"the commands, {goal}: best of {repeat} fresh processes (s); {load()}",
        ["command", "seconds", "ratio"],
        [[n, f"{t:.2f}", f"{t / peer:.2f}"] for n, t in timed.items()],
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, default=REPO / "data" / "sample")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--play-seconds", type=float, default=5.0)
    parser.add_argument("--only", choices=["browser", "play", "explain"])
    args = parser.parse_args()
    print(f"bench/studio.py over {args.data}; {load()}")
    if args.only in (None, "explain"):
        bench_explain(args.data, args.repeat)
    if args.only in (None, "browser", "play"):
        bench_browser(args.data, args.play_seconds, args.repeat, choosing=args.only != "play")


if __name__ == "__main__":
    main()
