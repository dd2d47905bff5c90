"""Replay: the replay device drives the live loop; `replay_episode` repeats an episode from
its seed and commands, byte for byte, on the machine that recorded it."""

from __future__ import annotations

import filecmp
import json
from pathlib import Path

import pytest
from cup_take import cup_take
from live_helpers import RULES, WORLDS, world_spec
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset import DatasetError, Demonstrator
from vrdemo.demonstrators import make_demonstrator
from vrdemo.devices.base import DeviceError
from vrdemo.devices.replay import ReplayDevice, Targets
from vrdemo.kb import KnowledgeBase
from vrdemo.record.dataset import episode_seed, prepare_dataset
from vrdemo.record.episode import (
    EpisodeInfo,
    RecordSettings,
    episode_meta,
    run_demonstration,
    write_episode,
)
from vrdemo.record.takes import (
    Session,
    demonstrate,
    find_episode,
    replay_episode,
    source_settings,
)
from vrdemo.sim import World, WorldSpec, load_world_spec
from vrdemo.sim.outcome import world_outcome

DATA_FILES = ("actions.parquet", "events.ttl", "frames.parquet", "particles.parquet")


def answers(dataset: Path, rules: str, goal: str) -> list[str]:
    """The goal's answers, as text (IRIs by their text)."""
    kb = KnowledgeBase.open(dataset)
    kb.consult(RULES / rules)
    return sorted(str({k: str(v) for k, v in a.items()}) for a in kb.ask(goal))


def same_files(a: Path, b: Path) -> dict[str, bool]:
    return {name: filecmp.cmp(a / name, b / name, shallow=False) for name in DATA_FILES}


def test_a_script_of_targets_demonstrates_a_world_without_code(tmp_path: Path) -> None:
    episode = cup_take(tmp_path / "takes")
    meta = json.loads((episode / "meta.json").read_text())
    assert meta["demonstrator"] == {"kind": "human", "device": "replay", "control_every_steps": 4}
    assert meta["outcome"] == {"cup_on_saucer": True, "success": True}
    assert meta["instruction"] == "put the cup on the saucer"
    assert answers(tmp_path / "takes", "cup.dl", "cup_success(Ep)") == [
        str({"Ep": "vrlog:cup_000000"})
    ]


def test_the_replay_device_repeats_a_take_exactly(tmp_path: Path) -> None:
    source = cup_take(tmp_path / "takes")
    # the take's own actions.parquet through the replay device, in a new live loop
    spec = world_spec("cup")
    targets = Targets.read(source / "actions.parquet")
    demonstrate(Session(spec, tmp_path / "again", ReplayDevice(targets), pace=False))
    again = tmp_path / "again" / "scenario=cup" / "episode=000000"
    assert same_files(source, again) == dict.fromkeys(DATA_FILES, True)
    assert answers(tmp_path / "again", "cup.dl", "cup_success(Ep)") == answers(
        tmp_path / "takes", "cup.dl", "cup_success(Ep)"
    )


def test_replay_of_a_take_is_byte_identical_and_rerecords_at_other_rates(tmp_path: Path) -> None:
    cup_take(tmp_path / "takes")
    source = find_episode(tmp_path / "takes", "cup_000000")
    settings = source_settings(source, None, None)
    meta = replay_episode(source, world_spec("cup"), tmp_path / "replayed", settings)
    replayed = tmp_path / "replayed" / "scenario=cup" / "episode=000000"
    assert same_files(source.folder, replayed) == dict.fromkeys(DATA_FILES, True)
    assert meta.demonstrator.replay_of == source.meta.iri
    assert meta.outcome == source.meta.outcome
    # at other rates: the same physics, logged more often
    faster = source_settings(source, 60.0, 30.0)
    meta = replay_episode(source, world_spec("cup"), tmp_path / "at60", faster)
    assert meta.physics.log_rate_hz == pytest.approx(60.0)
    assert meta.steps == source.meta.steps
    assert meta.events == source.meta.events
    with pytest.raises(DatasetError, match="never rewritten"):
        replay_episode(source, world_spec("cup"), tmp_path / "replayed", settings)


def record_scripted(dataset: Path, task: str, spec: WorldSpec, steps: int) -> Path:
    """A scripted episode of `task` in a tiny world, cut after `steps` physics steps."""
    info = EpisodeInfo(
        task, "000000", 0, episode_seed(5, 0), 5, Demonstrator(kind="scripted", task=task)
    )
    prepare_dataset(dataset, task)
    settings = RecordSettings()
    with World.build(spec, info.seed) as world:
        demo = make_demonstrator(task, world, info.seed)
        demo.max_steps = steps
        recording = run_demonstration(world, demo, settings)
        meta = episode_meta(info, world, demo, recording, world_outcome(world), settings.thresholds)
        return write_episode(dataset, info, world, recording, meta)


@pytest.mark.parametrize("task", ["pancake", "pizza"])
def test_replay_of_a_scripted_episode_is_byte_identical(tmp_path: Path, task: str) -> None:
    spec = world_spec(task)
    folder = record_scripted(tmp_path / "scripted", task, spec, steps=360)
    source = find_episode(tmp_path / "scripted", f"{task}_000000")
    replay_episode(source, spec, tmp_path / "replayed", source_settings(source, None, None))
    replayed = tmp_path / "replayed" / f"scenario={task}" / "episode=000000"
    assert source.meta.demonstrator.kind == "scripted"
    assert same_files(folder, replayed) == dict.fromkeys(DATA_FILES, True)


def test_a_take_whose_commands_are_not_all_logged_is_refused(tmp_path: Path) -> None:
    cup_take(tmp_path / "takes")
    source = find_episode(tmp_path / "takes", "000000")
    slow = source_settings(source, 10.0, None)  # frames (and actions) every 12 steps
    replay_episode(source, world_spec("cup"), tmp_path / "at10", slow)
    thinned = find_episode(tmp_path / "at10", "cup_000000")
    with pytest.raises(DeviceError, match="not every command of the take is logged"):
        replay_episode(thinned, world_spec("cup"), tmp_path / "again", slow)


def test_targets_scripts_are_checked(tmp_path: Path) -> None:
    script = tmp_path / "bad.csv"
    script.write_text("t,x,y,z,qx,qy,qz,qw,grip\n0,0,0,1,0,0,0,1,0\n1,0,oops,1,0,0,0,1,0\n")
    with pytest.raises(DeviceError, match=r"bad\.csv:3: not a number"):
        Targets.read(script, dt=0.01)
    script.write_text("t,x,y,z\n0,0,0,1\n")
    with pytest.raises(DeviceError, match="the header needs"):
        Targets.read(script, dt=0.01)
    script.write_text("step,x,y,z,qx,qy,qz,qw,grip\n4,0,0,1,0,0,0,1,0\n")
    with pytest.raises(DeviceError, match="the first target must be at step 0"):
        Targets.read(script)


def test_replay_re_simulates_the_recorded_world_not_the_checkouts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import vrdemo.record.takes
    import vrdemo.recorded_world
    from vrdemo.cli.demonstrate import other_world

    folder = cup_take(tmp_path / "takes")
    changed = tmp_path / "worlds"
    changed.mkdir()
    text = (WORLDS / "cup.yaml").read_text()
    assert "mass: 0.2" in text
    (changed / "cup.yaml").write_text(text.replace("mass: 0.2", "mass: 0.9"))
    for module in (vrdemo.recorded_world, vrdemo.record.takes):  # where worlds/ is read
        monkeypatch.setattr(module, "WORLDS", changed)
    code = CliRunner().invoke(
        app,
        [
            "replay",
            "-d",
            str(tmp_path / "takes"),
            "--episode",
            "cup_000000",
            "--out",
            str(tmp_path / "again"),
        ],
    )
    assert code.exit_code == 0, code.output
    again = tmp_path / "again" / "scenario=cup" / "episode=000000"
    assert same_files(folder, again) == dict.fromkeys(DATA_FILES, True)
    recorded = json.loads((folder / "meta.json").read_text())
    assert json.loads((again / "meta.json").read_text())["world"] == recorded["world"]
    # demonstrating with a recorded take's commands in another world says so
    assert other_world(folder, world_spec("cup")) is None
    note = other_world(folder, load_world_spec(changed / "cup.yaml"))
    assert note is not None and "recorded in another world than 'cup'" in note
