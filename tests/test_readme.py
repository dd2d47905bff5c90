"""The README's quick start, as a new user runs it: a fresh virtual environment, a copy of the
checkout, the main job. Slow (it installs the package): run with `pytest -m slow`."""

from __future__ import annotations

import re
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow
def test_quick_start_main_job_in_a_fresh_venv(tmp_path: Path) -> None:
    readme = (ROOT / "README.md").read_text()
    block = re.search(r"## Quick start\n\n```sh\n(.*?)```", readme, re.S)
    assert block is not None
    main_job = block.group(1).splitlines()[0]
    assert main_job == "pip install -e . && vrdemo query rules/pancake.dl"
    checkout = tmp_path / "vrdemo"
    shutil.copytree(
        ROOT,
        checkout,
        ignore=shutil.ignore_patterns(".git", ".venv", "*.egg-info", "__pycache__", ".*cache"),
    )
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    bin_dir = env_dir / "bin"
    result = subprocess.run(
        ["bash", "-c", f"PATH={bin_dir}:$PATH; {main_job}"],
        cwd=checkout,
        capture_output=True,
        text=True,
        timeout=1200,
    )
    assert result.returncode == 0, result.stderr[-2000:]
    assert "?- pancake_success(Ep), pancake_quality(Ep, Roundness)" in result.stdout
    assert re.search(r"\(\d+ answers?\)", result.stdout)
    assert "vrlog:pancake_" in result.stdout
