"""LeRobot itself consumes the export (slow: run with ``pytest -m slow tests/export``).

LeRobot 0.4.4 from PyPI, in its own virtual environment (tests/export/lerobot_venv.py; the
first run installs it, about 5.5 GB, then reruns reuse it), trains ACT for a few steps on
the CPU on an export of data/sample without cameras and on one with both cameras, writes a
copy of the camera export with its own writer, merges the two and loads the result, and
edits an export with its delete, split and remove-feature tools. The camera tests need the
system's FFmpeg libraries, which LeRobot's video decoder (torchcodec) loads: on Debian,
``apt-get install libavcodec59 libavformat59 libavutil57 libswscale6 libswresample4
libavdevice59 libavfilter8``. docs/export.md, "Checked with LeRobot", says what this shows.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path
from typing import Any

import pytest

from vrdemo.dataset import Dataset
from vrdemo.export import export_lerobot

from .conftest import SAMPLE
from .lerobot_schema import summary
from .lerobot_venv import FFMPEG_PACKAGES, has_ffmpeg_libraries, lerobot_python

pytestmark = pytest.mark.slow

CONSUMER = Path(__file__).with_name("lerobot_consumer.py")
FIXTURE = Path(__file__).resolve().parents[1] / "fixtures" / "lerobot-written" / "schema.json"
SCENARIO = "pancake"
NEWER = "0.7.1"  # the current LeRobot release, whose language columns --language writes
CAMERAS = ["scene:96x72", "hand:96x72"]
# A small ACT, so that a step takes seconds on a shared CPU; no pretrained backbone (its
# weights would come from the network).
ACT = [
    "--policy.type=act",
    "--policy.device=cpu",
    "--policy.push_to_hub=false",
    "--policy.pretrained_backbone_weights=null",
    "--policy.dim_model=64",
    "--policy.n_heads=2",
    "--policy.dim_feedforward=128",
    "--policy.n_encoder_layers=1",
    "--policy.n_decoder_layers=1",
    "--policy.chunk_size=5",
    "--policy.n_action_steps=5",
]


@pytest.fixture(scope="module")
def python() -> Path:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("needs data/sample")
    return lerobot_python()


@pytest.fixture(scope="module")
def home(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("lerobot-home")


def environment(home: Path) -> dict[str, str]:
    """Offline: LeRobot and Hugging Face never reach for the network."""
    return os.environ | {
        "HF_HUB_OFFLINE": "1",
        "HF_DATASETS_OFFLINE": "1",
        "HF_LEROBOT_HOME": str(home),
        "HF_HOME": str(home / "hf"),
        "WANDB_MODE": "disabled",
        "SVT_LOG": "1",
    }


def consume(python: Path, home: Path, *args: str) -> dict[str, Any]:
    done = subprocess.run(
        [str(python), str(CONSUMER), *args],
        capture_output=True,
        text=True,
        env=environment(home),
        timeout=3600,
    )
    assert done.returncode == 0, done.stderr[-4000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def train(python: Path, home: Path, root: Path, out: Path) -> str:
    done = subprocess.run(
        [
            str(python.parent / "lerobot-train"),
            f"--dataset.repo_id=vrdemo/{root.name}",
            f"--dataset.root={root}",
            *ACT,
            "--steps=2",
            "--batch_size=2",
            "--num_workers=0",
            "--wandb.enable=false",
            "--save_checkpoint=false",
            "--log_freq=1",
            f"--output_dir={out}",
        ],
        capture_output=True,
        text=True,
        env=environment(home),
        timeout=3600,
    )
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-4000:]
    return log


def shortest_episodes(count: int) -> list[str]:
    episodes = [e for e in Dataset.open(SAMPLE).episodes.values() if e.scenario == SCENARIO]
    return [e.id for e in sorted(episodes, key=lambda e: (e.meta.steps, e.id))[:count]]


@pytest.fixture(scope="module")
def plain(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plain") / "pancake"
    export_lerobot(SAMPLE, out, scenario=SCENARIO)
    return out


@pytest.fixture(scope="module")
def filmed_sample(tmp_path_factory: pytest.TempPathFactory) -> Path:
    if not has_ffmpeg_libraries():
        pytest.skip(f"LeRobot's video decoder needs FFmpeg's libraries: {FFMPEG_PACKAGES}")
    out = tmp_path_factory.mktemp("filmed") / "pancake_cameras"
    export_lerobot(SAMPLE, out, scenario=SCENARIO, episodes=shortest_episodes(2), cameras=CAMERAS)
    return out


def test_act_trains_on_the_export(python: Path, home: Path, plain: Path, tmp_path: Path) -> None:
    log = train(python, home, plain, tmp_path / "act")
    assert "step:2" in log and "End of training" in log


def test_act_trains_on_the_export_with_cameras(
    python: Path, home: Path, filmed_sample: Path, tmp_path: Path
) -> None:
    log = train(python, home, filmed_sample, tmp_path / "act")
    assert "step:2" in log and "End of training" in log


def test_merges_with_a_copy_lerobot_wrote(
    python: Path, home: Path, filmed_sample: Path, tmp_path: Path
) -> None:
    copy = tmp_path / "lerobot_written"
    written = consume(python, home, "rewrite", str(filmed_sample), str(copy), "1")
    assert written["episodes"] == 1
    if os.environ.get("VRDEMO_UPDATE_FIXTURE"):
        FIXTURE.write_text(json.dumps(summary(copy), indent=1, sort_keys=True) + "\n")
    # LeRobot still writes what the fast suite compares the export with.
    assert summary(copy) == json.loads(FIXTURE.read_text())
    merged = consume(python, home, "merge", str(filmed_sample), str(copy), str(tmp_path / "m"))
    ours = json.loads((filmed_sample / "meta/info.json").read_text())
    assert merged["episodes"] == ours["total_episodes"] + 1
    assert merged["frames"] == merged["total_frames"] == ours["total_frames"] + written["frames"]
    assert merged["images"] == {
        key: [3, 72, 96] for key in ("observation.images.scene", "observation.images.hand")
    }
    assert merged["window"] == [3, 8]
    sources = merged["sources"]
    iris = merged["provenance"]["vrdemo/source_iri"]
    assert len(sources) == merged["episodes"]
    for iri in sources.values():  # every frame still names its source
        assert iri.startswith("http://vrdemo.org/kb/log#pancake_")
    assert str(sources["0"]) in iris  # and the export's own rows keep their columns


def test_language_columns_read_with_the_current_lerobots_features(
    python: Path, home: Path, tmp_path: Path
) -> None:
    """lerobot 0.7.1 (the current release) needs Python 3.12 and a PyTorch this machine has
    not, so it is not installed: its wheel is fetched without dependencies and the datasets
    features its language.py gives the language columns read the --language export."""
    wheel_dir = python.parent.parent / "wheels"
    if not list(wheel_dir.glob(f"lerobot-{NEWER}-*.whl")):
        subprocess.run(
            [
                str(python),
                "-m",
                "pip",
                "download",
                "-q",
                "--no-deps",
                "--only-binary=:all:",
                "--python-version",
                "3.12",
                f"lerobot=={NEWER}",
                "-d",
                str(wheel_dir),
            ],
            check=True,
        )
    wheel = next(wheel_dir.glob(f"lerobot-{NEWER}-*.whl"))
    out = tmp_path / "language"
    export_lerobot(SAMPLE, out, scenario=SCENARIO, episodes=shortest_episodes(1), language=True)
    read = consume(python, home, "language", str(out), str(wheel))
    info = json.loads((out / "meta/info.json").read_text())
    assert read["rows"] == info["total_frames"]
    texts = [text for text, _, _ in read["persistent"]]
    assert texts[0].startswith("reach for the ") and {s for _, s, _ in read["persistent"]} == {
        "subtask"
    }
    assert read["events"] == []


def test_edit_tools_keep_each_episodes_source(
    python: Path, home: Path, plain: Path, tmp_path: Path
) -> None:
    edited = consume(python, home, "edit", str(plain), str(tmp_path / "edits"))
    original = consume(python, home, "load", str(plain))
    before = list(original["sources"].values())
    assert edited["deleted"]["episodes"] == original["episodes"] - 1
    assert list(edited["deleted"]["sources"].values()) == before[1:]
    halves = list(edited["train"]["sources"].values()) + list(edited["val"]["sources"].values())
    assert sorted(halves) == sorted(before)
    # remove-feature copies meta/episodes whole: the provenance columns stay too.
    assert edited["removed"]["sources"] == original["sources"]
    assert "vrdemo/source_iri" in edited["removed"]["provenance"]
