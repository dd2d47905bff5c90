"""The studio and explanations: how fast an episode is drawn, how fast it plays, and what an
explanation costs against the query it explains.

    python bench/studio.py [--data data/sample] [--repeat 3] [--play-seconds 5]
                           [--only browser|play|explain] [--trace] [--window 1400x860]

Table 1, choosing an episode (headless Chromium, Playwright, the studio served in this
process): the time from the click on an episode's row to its first drawn frame (the page's
own clock: ``studio.stats.firstFrameMs``, the three requests, decoding, drawing), the first
time (the server reads the Parquet files) and again (its replay cache), for every episode;
the peer is reading the same episode's frames and particles with pyarrow in this process.

Table 2, playing (pancake/000000, the studio's window, 1400 x 860, the canvas at its full
size, one drawn pixel per CSS pixel): frames presented per second while the replay plays
(goal: the recorded 30), counted by Chromium itself: the display compositor's frames whose
damage covered the canvas (tracing: a new picture of the world reached the screen), against
the replay's frames the page's controls showed and its view drew, and the page's animation
frames; the studio as it ships, drawing in a worker (``?draw=worker``), and the peer, whole
frames on the page's main thread (``?draw=main&redraw=full``: how the studio drew before);
each arm ``--repeat`` times, the arms in turn. And what a frame costs, steadier than any rate
on a shared machine: the CPU time Chromium spent per frame presented, by process and by
thread (/proc): the page (renderer: its main thread, the worker, the compositor) and the GPU
process (SwiftShader's threads, the display compositor).

Table 3, explanations: ``kb.explain(goal)`` against ``kb.ask(goal)`` of the same goal in the
same process, the best of ``--repeat`` each (wall clock and the process's CPU time), for
every episode's success goal of the shipped rules and for each rule file's ``?-`` query;
and the two commands, ``vrdemo why`` against
``vrdemo query --goal``, for rules/pancake.dl's failed episode 4 (each in a fresh process).
Goal: ``why`` within 3 times its query.
"""

from __future__ import annotations

import argparse
import json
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
def bench_browser(
    data: Path,
    play_seconds: float,
    repeat: int,
    window: tuple[int, int],
    choosing: bool = True,
    stages: bool = False,
) -> None:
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
        bench_play(browser, server.url, key, seconds, repeat, window)
        if stages:
            bench_stages(browser, server.url, key, seconds, window)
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
    await new Promise((done) => setTimeout(done, 300)); // the first frame drawn, settled
    const drawn = studio.view.stats.drawn;
    const before = {...studio.view.stats.drawing};
    performance.mark("vrdemo-play-start");
    studio.play();
    requestAnimationFrame(count);
    const start = performance.now();
    await new Promise((done) => setTimeout(done, seconds * 1000));
    const elapsed = (performance.now() - start) / 1000;
    performance.mark("vrdemo-play-end");
    const asked = studio.stats.played;
    const frames = studio.view.stats.drawn - drawn;
    const after = {...studio.view.stats.drawing};
    studio.pause();
    const box = studio.view.canvas.getBoundingClientRect();
    const draws = {};
    for (const key of Object.keys(after)) draws[key] = after[key] - (before[key] || 0);
    return {elapsed, asked, frames, ticks, draws, view: studio.view.constructor.name,
            canvas: [box.left, box.top, box.width, box.height].map(Math.round),
            buffer: [studio.view.canvas.width, studio.view.canvas.height]};
}"""
"""Play for a while between two marks of the page's (found again in the trace); the replay
frames the page's controls showed, those its view drew, the animation frames (the page's
main thread), the view's draws by kind (full, partial: only where things moved, unchanged:
not drawn) and the pixels they filled, which view drew, and where the canvas is."""

TRACED = ["viz", "benchmark", "blink.user_timing"]
"""Tracing categories of the rate arms: few events (a handful a display frame)."""

PLAY_PAGES = ["", "?draw=worker", "?draw=main&redraw=full"]
"""The query strings of the arms, each in the window of ``--window``: the studio as it
ships (here, software WebGL: drawn on the page's main thread, only where things moved);
drawn in a worker (OffscreenCanvas); and the peer, whole frames on the main thread, as the
studio drew before."""


def open_arm(browser: Any, url: str, arm: tuple[tuple[int, int], str]) -> Any:
    """A page of the studio in an arm's window and with its query string, its first episode
    drawn."""
    (width, height), query = arm
    page = browser.new_page(viewport={"width": width, "height": height})
    page.goto(url + query)
    page.wait_for_function(
        "window.studio && window.studio.ready && studio.stats.firstFrameMs !== null",
        timeout=60_000,
    )
    return page


def trace_events(trace: bytes) -> list[dict[str, Any]]:
    data = json.loads(trace)
    return data["traceEvents"] if isinstance(data, dict) else data


def presented(events: list[dict[str, Any]], canvas: list[int]) -> tuple[int, int, float]:
    """Between the page's two marks: the frames the display compositor drew and swapped (what
    reaches the screen), those of them whose damage covered the canvas (a new picture of the
    world in it), and the seconds between the marks. The damage is the display's own record
    (`DirectRenderer::DrawFrame ProcessForOverlays`'s root damage rect, in page pixels at a
    device pixel ratio of 1); each display frame is followed by `Display::FrameDisplayed`."""
    marks = {e["name"]: e["ts"] for e in events if e["name"].startswith("vrdemo-play-")}
    start, end = marks["vrdemo-play-start"], marks["vrdemo-play-end"]
    left, top, width, height = canvas
    displayed = with_canvas = 0
    damage = None
    for event in sorted(events, key=lambda e: e["ts"]):
        if not start <= event["ts"] <= end:
            continue
        if event["name"] == "DirectRenderer::DrawFrame ProcessForOverlays":
            damage = event["args"]["root_damage_rect"]
        elif event["name"] == "Display::FrameDisplayed":
            displayed += 1
            if damage is not None:
                x, y, w, h = (int(v) for v in damage.replace("x", " ").replace(",", " ").split())
                if x < left + width and left < x + w and y < top + height and top < y + h:
                    with_canvas += 1
            damage = None
    return displayed, with_canvas, (end - start) / 1e6


def browser_cpu() -> dict[str, float] | None:
    """CPU seconds used so far by this process's Chromium processes, by kind (``renderer``:
    the page; ``gpu-process``: WebGL, which SwiftShader runs on its own threads, and the
    compositing of the page), and by thread (``renderer/CrRendererMain``, ``gpu-process/
    VizCompositorTh``: /proc's names, cut to 15 characters, thread pools' numbers dropped),
    from /proc; None where there is no /proc."""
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
        for task in (proc / str(pid) / "task").iterdir():
            try:
                name = (task / "comm").read_text().strip().rstrip("0123456789").strip()
                fields = (task / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            thread = f"{kind}/{name}"
            used[thread] = used.get(thread, 0.0) + (int(fields[11]) + int(fields[12])) / tick
    return used


def bench_play(
    browser: Any, url: str, key: str, seconds: float, repeat: int, window: tuple[int, int]
) -> None:
    """Table 2: each arm ``repeat`` times, in turn (the load drifts). Frames presented: the
    display compositor's frames that drew a new picture into the canvas (Chromium's tracing);
    the replay's frames asked for and drawn by the view (the page's counts); the CPU time
    Chromium spent per frame presented, from /proc (steadier than any rate on a shared
    machine: it says what 30 frames a second cost)."""
    arms = [(window, query) for query in PLAY_PAGES]
    runs: dict[int, list[dict[str, Any]]] = {i: [] for i in range(len(arms))}
    for _ in range(repeat):
        for arm, played in enumerate(arms):
            page = open_arm(browser, url, played)
            browser.start_tracing(page=page, categories=TRACED)
            before = browser_cpu()
            got = page.evaluate(PLAY, seconds)
            after = browser_cpu()
            trace = trace_events(browser.stop_tracing())
            displayed, with_canvas, elapsed = presented(trace, got["canvas"])
            cpu = None
            if before is not None and after is not None and with_canvas:
                cpu = {k: 1000 * (after[k] - before.get(k, 0.0)) / with_canvas for k in after}
            runs[arm].append(
                {
                    "presented": with_canvas / elapsed,
                    "displayed": displayed / elapsed,
                    "asked": got["asked"] / got["elapsed"],
                    "drawn": got["frames"] / got["elapsed"],
                    "ticks": got["ticks"] / got["elapsed"],
                    "view": got["view"],
                    "canvas": got["canvas"][2:],
                    "filled": got["draws"]["pixels"]
                    / max(1, got["frames"] * got["buffer"][0] * got["buffer"][1]),
                    "partial": got["draws"]["partial"] / max(1, got["frames"]),
                    "cpu": cpu,
                }
            )
            page.close()
    rows = []
    for arm, ((width, height), query) in enumerate(arms):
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
                query or "(as it ships)",
                got[0]["view"],
                "whole frames" if "redraw=full" in query else "what moved",
                f"{canvas[0]}x{canvas[1]}",
                spread("presented"),
                f"{statistics.median(run['presented'] for run in got) / 30:.2f}",
                f"{statistics.median(run['partial'] for run in got):.2f}",
                f"{statistics.median(run['filled'] for run in got):.2f}",
                spread("drawn"),
                spread("asked"),
                spread("displayed"),
                spread("ticks"),
                "-" if page_ms is None else f"{page_ms:.1f}",
                "-" if gpu_ms is None else f"{gpu_ms:.1f}",
            ]
        )
    table(
        f"playing {key} for {seconds:g} s, {repeat} runs of each (median (range)); {load()}",
        [
            "window",
            "page",
            "view",
            "draws",
            "canvas",
            "presented/s",
            "presented/30",
            "partial draws",
            "pixels filled",
            "drawn/s",
            "asked/s",
            "display frames/s",
            "animation frames/s",
            "CPU ms/presented: page",
            "GPU process",
        ],
        rows,
    )
    threads: dict[str, list[str]] = {}
    for arm in range(len(arms)):
        cpus = [run["cpu"] for run in runs[arm] if run["cpu"]]
        for name in {n for c in cpus for n in c if "/" in n}:
            threads.setdefault(name, ["-"] * len(arms))[arm] = (
                f"{statistics.median(c.get(name, 0.0) for c in cpus):.2f}"
            )
    shown = sorted(
        (row for row in threads.items() if max(float(v) for v in row[1] if v != "-") >= 0.1),
        key=lambda row: -max(float(v) for v in row[1] if v != "-"),
    )
    table(
        "where a presented frame's CPU goes: ms per frame presented, by Chromium thread",
        ["thread", *(arm_name(arm) for arm in arms)],
        [[name, *values] for name, values in shown],
    )


STAGE_CATEGORIES = [
    *TRACED,
    "devtools.timeline",
    "disabled-by-default-devtools.timeline",
    "blink",
    "cc",
    "gpu",
    "toplevel",
]
STAGES = [  # (what, Chromium's thread, its trace event)
    (
        "page: a main frame (scripts, style, layout, paint, commit)",
        "CrRendererMain",
        "ProxyMain::BeginMainFrame",
    ),
    (
        "page: animation-frame scripts (the studio, three.js)",
        "CrRendererMain",
        "FireAnimationFrame",
    ),
    ("page: waiting for the canvas's pixels (readback)", "CrRendererMain", "GLES2::ReadPixels"),
    ("worker: animation-frame scripts (three.js)", "DedicatedWorker thread", "FireAnimationFrame"),
    (
        "worker: the canvas's pixels, read back and copied",
        "DedicatedWorker thread",
        "WebGLRenderingContextBase::CopyRenderingResultsFromDrawingBufferToResource",
    ),
    ("GPU process: WebGL's commands run (SwiftShader)", "CrGpuMain", "CommandBuffer::Flush"),
    (
        "GPU process: the display compositor draws the page",
        "VizCompositorThread",
        "Display::DrawAndSwap",
    ),
]
"""Where a frame's time goes, stage by stage: each a trace event on its thread."""


def bench_stages(browser: Any, url: str, key: str, seconds: float, window: tuple[int, int]) -> None:
    """Table 2b (``--trace``): each arm played once more under Chromium's tracing with the
    categories that time each stage of a frame; per frame presented, each stage's wall time
    (waits included) and its thread's CPU time. Tracing this much costs time of its own: the
    rates of Table 2 are measured with only the few events their count needs."""
    arms = [(window, query) for query in PLAY_PAGES]
    columns: list[list[str]] = []
    for arm in arms:
        page = open_arm(browser, url, arm)
        browser.start_tracing(page=page, categories=STAGE_CATEGORIES)
        got = page.evaluate(PLAY, seconds)
        events = trace_events(browser.stop_tracing())
        page.close()
        _, frames, _ = presented(events, got["canvas"])
        threads = {
            (e["pid"], e["tid"]): e["args"]["name"]
            for e in events
            if e.get("ph") == "M" and e["name"] == "thread_name"
        }
        marks = {e["name"]: e["ts"] for e in events if e["name"].startswith("vrdemo-play-")}
        column = [f"{frames}"]
        for _, thread, name in STAGES:
            found = [
                e
                for e in events
                if e["name"] == name
                and e.get("ph") == "X"
                and threads.get((e["pid"], e["tid"])) == thread
                and marks["vrdemo-play-start"] <= e["ts"] <= marks["vrdemo-play-end"]
            ]
            wall = sum(e.get("dur", 0) for e in found) / 1000 / max(1, frames)
            cpu = sum(e.get("tdur", 0) for e in found) / 1000 / max(1, frames)
            column.append(f"{wall:.1f} / {cpu:.1f}" if found else "-")
        columns.append(column)
    rows = [
        [what, *(column[i] for column in columns)]
        for i, what in enumerate(["frames presented (traced)", *(s[0] for s in STAGES)])
    ]
    table(
        f"where a frame's time goes, traced: ms per frame presented, wall / CPU; {load()}",
        ["stage", *(arm_name(arm) for arm in arms)],
        rows,
    )


def arm_name(arm: tuple[tuple[int, int], str]) -> str:
    (width, height), query = arm
    return f"{width}x{height} {query or '(as it ships)'}"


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
    parser.add_argument(
        "--trace", action="store_true", help="and where a played frame's time goes (tracing)"
    )
    parser.add_argument(
        "--window", default="1400x860", help="the window the replay plays in (WIDTHxHEIGHT)"
    )
    args = parser.parse_args()
    print(f"bench/studio.py over {args.data}; {load()}")
    if args.only in (None, "explain"):
        bench_explain(args.data, args.repeat)
    if args.only in (None, "browser", "play"):
        bench_browser(
            args.data,
            args.play_seconds,
            args.repeat,
            tuple(int(v) for v in args.window.split("x")),  # type: ignore[arg-type]
            choosing=args.only != "play",
            stages=args.trace,
        )


if __name__ == "__main__":
    main()
