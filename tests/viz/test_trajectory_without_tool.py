"""`vrdemo plot trajectory` in a world without a tool assist (the cup world): without --model
it says which option names the model to draw and which models there are; with it, it draws."""

from __future__ import annotations

from pathlib import Path

import pytest
from cup_take import cup_take
from typer.testing import CliRunner

from vrdemo.cli import app


@pytest.fixture(scope="module")
def cup(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("cup") / "takes"
    cup_take(out)
    return out


def plot(data: Path, out: Path, *options: str) -> tuple[int, str]:
    args = ["plot", "trajectory", "--data", str(data), "--episode", "cup_000000"]
    result = CliRunner().invoke(app, [*args, "--out", str(out), *options])
    return result.exit_code, result.output


def test_without_model_it_names_the_option_and_the_models(cup: Path, tmp_path: Path) -> None:
    code, output = plot(cup, tmp_path / "t.png")
    assert code == 2, output
    assert "world cup: no tool assist names a tool to draw" in output
    assert "--model NAME" in output and "cup, saucer, hand" in output
    assert "Traceback" not in output and not (tmp_path / "t.png").exists()


def test_with_model_it_draws_the_models_path(cup: Path, tmp_path: Path) -> None:
    code, output = plot(cup, tmp_path / "t.png", "--model", "cup")
    assert code == 0, output
    assert (tmp_path / "t.png").stat().st_size > 1000
