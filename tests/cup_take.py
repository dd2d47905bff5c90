"""A take of the cup world (no tool, no particles), demonstrated from worlds/cup.targets.csv
through the replay device: a person's episode, with an actions.parquet that replay reads."""

from __future__ import annotations

from pathlib import Path

from vrdemo.devices.replay import ReplayDevice, Targets
from vrdemo.record.takes import Session, demonstrate
from vrdemo.sim.spec import WORLDS, load_world_spec


def cup_take(out: Path, seed: int = 0) -> Path:
    """The take recorded into the dataset ``out``; returns its episode folder."""
    spec = load_world_spec(WORLDS / "cup.yaml")
    targets = Targets.read(WORLDS / "cup.targets.csv", dt=spec.physics.dt)
    demonstrate(Session(spec, out, ReplayDevice(targets), base_seed=seed, pace=False))
    return next((out / "scenario=cup").glob("episode=*"))
