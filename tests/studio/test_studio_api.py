"""The studio's JSON API over data/sample: episodes, replays, events, the console (the same
answers as `vrdemo query`), explanations, figures, and no way out of its folders."""

from __future__ import annotations

import json
import shutil
import signal
import socket
import subprocess
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from served import RULES, SAMPLE, Client
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset.models import migrate_meta_2, world_digest
from vrdemo.studio import create_studio_app
from vrdemo.web.poses import unpack_frame
from vrdemo.web.server import WebServer

EPISODE = SAMPLE / "scenario=pancake" / "episode=000004"


def split(blob: bytes) -> list[bytes]:
    out, offset = [], 0
    while offset < len(blob):
        n_links, n_particles = np.frombuffer(blob, "<u4", 2, offset + 16)
        size = 24 + 4 * (7 * int(n_links) + 3 * int(n_particles))
        out.append(blob[offset : offset + size])
        offset += size
    return out


def test_the_episodes_with_their_demonstrator_and_outcome(client: Client) -> None:
    episodes = client.json("/api/episodes")
    assert len(episodes) == 20
    first = episodes[0]
    assert first["key"] == "pancake/000000" and first["scenario"] == "pancake"
    assert first["demonstrator"] == "scripted (pancake)"
    meta = json.loads((EPISODE / "meta.json").read_text())
    four = next(e for e in episodes if e["key"] == "pancake/000004")
    assert four["outcome"] == meta["outcome"] and four["success"] is False
    assert four["why"] == {
        "rules": ["pancake.dl"],
        "goal": "pancake_success(vrlog:pancake_000004)",
    }
    assert all((e["why"] is None) == (e["success"] is not False) for e in episodes)


def test_a_replay_is_the_recorded_frames(client: Client) -> None:
    scene = client.json("/api/episodes/pancake/000004/scene")
    status, blob = client.get("/api/episodes/pancake/000004/frames")
    assert status == 200
    frames = [unpack_frame(part) for part in split(blob)]
    assert len(frames) == scene["frames"]
    bodies = scene["scene"]["bodies"]
    table = pq.read_table(EPISODE / "frames.parquet").to_pylist()
    steps = sorted({row["step"] for row in table})
    assert [f.step for f in frames] == steps
    # every link of every frame is where frames.parquet has it
    slot = {(b["model"], b["link"]): i for i, b in enumerate(bodies)}
    index = {step: i for i, step in enumerate(steps)}
    for row in table:
        pose = frames[index[row["step"]]].links[slot[(row["model"], row["link"])]]
        expected = [row[c] for c in ("x", "y", "z", "qx", "qy", "qz", "qw")]
        assert pose.tolist() == np.asarray(expected, dtype=np.float32).tolist()
    # the particles where they were logged (10 Hz against the frames' 30 Hz), all 250 then
    logged = [f for f in frames if len(f.particles)]
    rows = pq.read_table(EPISODE / "particles.parquet", columns=["step"]).to_pylist()
    particle_steps = sorted({r["step"] for r in rows})
    assert [f.step for f in logged] == particle_steps
    assert {len(f.particles) for f in logged} == {250}


def test_the_event_timeline(client: Client) -> None:
    events = client.json("/api/episodes/pancake/000004/events")
    assert [e["start"] for e in events] == sorted(e["start"] for e in events)
    grasp = next(e for e in events if e["name"] == "vrlog:pancake_000004_GraspingSomething_1")
    assert (grasp["start"], grasp["end"], grasp["class"]) == (1.6, 7.9, "knowrob:GraspingSomething")
    assert grasp["objects"] == ["batter_bottle"]
    meta = json.loads((EPISODE / "meta.json").read_text())
    assert len(events) == sum(meta["events"].values())


EPISODE_NAMES = [
    "pancake/000004",
    "000004?scenario=pancake",
    "4?scenario=pancake",
    "pancake_000004",
    "vrlog:pancake_000004",
    "http://vrdemo.org/kb/log%23pancake_000004",
    "http%3A%2F%2Fvrdemo.org%2Fkb%2Flog%23pancake_000004",
]


def test_every_name_of_an_episode_reaches_it(client: Client) -> None:
    expected = client.json("/api/episodes/pancake/000004/events")
    for name in EPISODE_NAMES:
        path, _, query = name.partition("?")
        tail = f"?{query}" if query else ""
        assert client.json(f"/api/episodes/{path}/events{tail}") == expected, name
        scene = client.json(f"/api/episodes/{path}/scene{tail}")
        assert scene["scene"]["instruction"] == "make a pancake", name
    status, png = client.get("/api/figures/sauce.png?episode=vrlog:pizza_000001")
    assert status == 200 and png.startswith(b"\x89PNG")


def test_an_unknown_or_ambiguous_name_is_a_404_that_says_why(client: Client) -> None:
    status, body = client.get("/api/episodes/pancake_00004/events")
    detail = json.loads(body)["detail"]
    assert status == 404 and "no episode pancake_00004" in detail, detail
    assert "close matches: pancake_000004" in detail
    status, body = client.get("/api/episodes/000004/events")
    detail = json.loads(body)["detail"]
    assert status == 404 and "several scenarios (pancake, pizza)" in detail, detail
    status, body = client.get("/api/figures/sauce.png?episode=pizza_999")
    assert status == 404 and "no episode pizza_999" in json.loads(body)["detail"]


def test_the_console_gives_the_answers_of_vrdemo_query(client: Client) -> None:
    for rules, goal in (
        ("pancake.dl", "pancake_success(Ep), pancake_quality(Ep, Roundness)"),
        ("pizza.dl", "pizza_success(Ep), topping_on_pizza(Ep, knowrob:'Cheese', N)"),
    ):
        status, result = client.post("/api/query", {"rules": [rules], "goal": goal})
        assert status == 200
        run = CliRunner().invoke(
            app,
            ["query", str(RULES / rules), "-d", str(SAMPLE), "-g", goal, "-f", "json"],
        )
        assert run.exit_code == 0
        assert [a["values"] for a in result["answers"]] == json.loads(run.stdout)
        scenario = rules.removesuffix(".dl")
        assert all(a["episode"].split("/")[0] == scenario for a in result["answers"])


def test_a_mistake_in_the_console_is_its_message_with_a_caret(client: Client) -> None:
    status, result = client.post(
        "/api/query", {"rules": ["pancake.dl"], "goal": "pancake_success(Ep"}
    )
    assert status == 200
    error = result["error"]
    assert error["kind"] == "syntax error" and (error["line"], error["column"]) == (1, 19)
    assert error["text"].splitlines()[-2:] == ["pancake_success(Ep", " " * 18 + "^"]
    status, result = client.post("/api/query", {"rules": ["pancake.dl"], "goal": "nope(X)"})
    assert status == 200 and "unknown predicate nope/1" in result["error"]["message"]
    status, result = client.post("/api/query", {"rules": ["../pyproject.toml"], "goal": "true"})
    assert status == 400
    status, result = client.post("/api/explain", {"rules": ["pancake.dl"], "goal": "p(("})
    assert status == 200 and result["error"]["kind"] == "syntax error"


def test_explanations_name_their_episodes(client: Client) -> None:
    status, result = client.post(
        "/api/explain", {"rules": ["pancake.dl"], "goal": "pancake_success(vrlog:pancake_000004)"}
    )
    assert status == 200 and result["holds"] is False
    assert result["path"][-1]["goal"] == "\\+batter_spilled(vrlog:pancake_000004)"
    assert result["episodes"] == {"http://vrdemo.org/kb/log#pancake_000004": "pancake/000004"}


def test_the_figures(client: Client) -> None:
    for path in (
        "/api/figures/shapes.png",
        "/api/figures/pour.png",
        "/api/figures/sauce.png?episode=pizza/000001",
    ):
        status, png = client.get(path)
        assert status == 200 and png.startswith(b"\x89PNG"), path
    assert client.get("/api/figures/nope.png")[0] == 404
    assert client.get("/api/figures/sauce.png?episode=pizza/999")[0] == 404


def test_nothing_outside_the_dataset_and_the_assets_is_served(client: Client) -> None:
    secret = (Path(__file__).resolve().parents[2] / "pyproject.toml").read_bytes()
    for path in (
        "/studio/../app.py",
        "/studio/%2e%2e/app.py",
        "/studio/..%2fapp.py",
        "/studio/%2e%2e%2f%2e%2e%2f%2e%2e%2fpyproject.toml",
        "/static/..%2f..%2f..%2fpyproject.toml",
        "/studio//etc/passwd",
        "/api/episodes/..%2f..%2f..%2fpyproject.toml/frames",
        "/api/episodes/pancake/..%2f..%2f..%2f..%2fpyproject.toml/frames",
        "/api/episodes/scenario=pancake/episode=000004/frames",
        "/api/figures/..%2f..%2fpyproject.toml.png",
        "/api/figures/shapes.png?episode=../../pyproject.toml",
    ):
        status, body = client.get(path)
        assert status in (400, 404, 405), (path, status)
        assert secret[:200] not in body and b"root:" not in body, path


def test_the_command_refuses_a_missing_dataset_and_a_busy_port(tmp_path: Path) -> None:
    run = CliRunner().invoke(app, ["studio", str(tmp_path / "none")])
    assert run.exit_code == 2 and "no such dataset folder" in run.stderr
    (tmp_path / "empty").mkdir()
    run = CliRunner().invoke(app, ["studio", str(tmp_path / "empty")])
    assert run.exit_code == 2 and "not a vrdemo dataset" in run.stderr
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        run = CliRunner().invoke(app, ["studio", str(SAMPLE), "--port", str(port)])
    assert run.exit_code == 2 and f"port {port}" in run.stderr and "in use" in run.stderr


def copy_episodes(tmp_path: Path, *names: str) -> Path:
    """A dataset of a few of data/sample's pancake episodes."""
    data = tmp_path / "data"
    (data / "scenario=pancake").mkdir(parents=True)
    shutil.copy(SAMPLE / "dataset.json", data / "dataset.json")
    info = json.loads((data / "dataset.json").read_text())
    info["scenarios"] = ["pancake"]
    (data / "dataset.json").write_text(json.dumps(info))
    for name in names:
        shutil.copytree(
            SAMPLE / "scenario=pancake" / f"episode={name}",
            data / "scenario=pancake" / f"episode={name}",
        )
    return data


def test_an_episode_that_cannot_be_replayed_says_so(tmp_path: Path) -> None:
    data = copy_episodes(tmp_path, "000003", "000004")
    meta_path = data / "scenario=pancake" / "episode=000004" / "meta.json"
    meta = migrate_meta_2(json.loads(meta_path.read_text()))
    meta["world"] = {"name": "pancake", "objects": "not a mapping"}  # recorded, but broken
    meta["world_sha256"] = world_digest(meta["world"])
    meta_path.write_text(json.dumps(meta))
    with WebServer(create_studio_app(data, RULES), port=0) as server:
        client = Client(server.url)
        assert client.get("/api/episodes/pancake/000003/scene")[0] == 200
        status, body = client.get("/api/episodes/pancake/000004/scene")
        assert status == 422
        assert "episode pancake/000004 cannot be replayed" in json.loads(body)["detail"]


def test_a_damaged_meta_json_stops_the_studio_before_it_serves(tmp_path: Path) -> None:
    data = copy_episodes(tmp_path, "000003")
    meta_path = data / "scenario=pancake" / "episode=000003" / "meta.json"
    meta_path.write_text(meta_path.read_text().replace('"seed"', '"sed"', 1))
    run = CliRunner().invoke(app, ["studio", str(data), "--port", "0"])
    assert run.exit_code == 2 and "meta.json" in run.stderr


def ctrl_c_as_in_a_terminal() -> None:
    """A child's SIGINT as a terminal's Ctrl-C finds it: a shell script's background job
    (`.ci/run &`) ignores SIGINT, its children inherit that, and Python then installs no
    KeyboardInterrupt handler: the studio served on after the test's Ctrl-C."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_the_command_serves_until_stopped() -> None:
    process = subprocess.Popen(
        [sys.executable, "-m", "vrdemo", "studio", str(SAMPLE), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=ctrl_c_as_in_a_terminal,
    )
    try:
        assert process.stdout is not None
        line = process.stdout.readline()  # "vrdemo studio: DATA at URL (Ctrl-C to stop)"
        url = line.split(" at ")[1].split()[0]
        episodes = Client(url).json("/api/episodes")
        assert len(episodes) == 20
    finally:
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30) == 0
