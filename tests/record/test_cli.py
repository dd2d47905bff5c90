"""`vrdemo record` with bad options: a clear message and exit code 2, never a traceback."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from vrdemo import __version__
from vrdemo.cli import app
from vrdemo.record.scenarios import task_names


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, ["record", *args])
    assert result.exception is None or isinstance(result.exception, SystemExit)
    return result.exit_code, result.output


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["omelette", "-n", "1", "--out", "{out}"], "unknown task 'omelette'"),
        (["pancake", "-n", "0", "--out", "{out}"], "--count"),
        (["pancake", "-n", "2", "--out", "{out}", "--rate", "0"], "--rate"),
        (["pancake", "-n", "2", "--out", "{out}", "--particle-rate", "-1"], "--particle-rate"),
        (["pancake", "-n", "2", "--out", "{out}", "--jobs", "0"], "--jobs"),
        (["pancake", "-n", "2", "--out", "{out}", "--seed", "-3"], "--seed"),
        (["pancake", "-n", "two", "--out", "{out}"], "--count"),
        (["pancake", "-n", "2"], "--out"),
    ],
)
def test_bad_options_exit_2_with_a_message(tmp_path: Path, args: list[str], message: str) -> None:
    code, output = _run(*[a.format(out=tmp_path / "data") for a in args])
    assert code == 2
    assert message in output
    assert "Traceback" not in output
    assert not (tmp_path / "data").exists()


needs_tasks = pytest.mark.skipif(not task_names(), reason="vrdemo.demonstrators not merged yet")


@needs_tasks
def test_out_that_is_a_file_is_refused(tmp_path: Path) -> None:
    target = tmp_path / "file"
    target.write_text("not a folder")
    code, output = _run(task_names()[0], "-n", "1", "--out", str(target))
    assert code == 2 and "is not a folder" in output


@needs_tasks
def test_dataset_of_another_version_is_refused(tmp_path: Path) -> None:
    out = tmp_path / "d[run]"  # named as it is, not read as console markup
    out.mkdir()
    (out / "dataset.json").write_text(json.dumps({"vrdemo_version": "0.0.0"}))
    code, output = _run(task_names()[0], "-n", "1", "--out", str(out))
    assert code == 2
    assert f"{out / 'dataset.json'}" in output.replace("\n", "") and "vrdemo_version" in output


@needs_tasks
@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[]", "dataset.json: not a JSON object (found list)"),
        ('{"name": "x", "schema_version": 3, "vrdemo_version": "0.1.0"}', "scenarios: missing"),
        (
            '{"name": "x", "schema_version": 3, "vrdemo_version": "0.1.0", "scenarios": 7}',
            "scenarios: input should be a valid list",
        ),
        ("{not json", "dataset.json: not valid JSON"),
    ],
)
def test_a_bad_dataset_json_is_an_error_not_a_traceback(
    tmp_path: Path, text: str, message: str
) -> None:
    (tmp_path / "dataset.json").write_text(text.replace("0.1.0", __version__))
    code, output = _run(task_names()[0], "-n", "1", "--out", str(tmp_path))
    assert code == 2 and message in " ".join(output.split()), output
    assert "Traceback" not in output


@needs_tasks
def test_an_episode_whose_meta_is_not_json_is_an_error(tmp_path: Path) -> None:
    task = task_names()[0]
    info = {"name": "x", "schema_version": 3, "vrdemo_version": __version__, "scenarios": [task]}
    (tmp_path / "dataset.json").write_text(json.dumps(info))
    meta = tmp_path / f"scenario={task}" / "episode=000000" / "meta.json"
    meta.parent.mkdir(parents=True)
    meta.write_text("{truncated")
    code, output = _run(task, "-n", "1", "--out", str(tmp_path))
    assert code == 2 and "meta.json: not valid JSON" in " ".join(output.split()), output
    assert "Traceback" not in output


def test_ray_without_ray_installed_says_how_to_install_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails, as without the extra
    code, output = _run("pancake", "-n", "1", "--out", str(tmp_path / "d"), "--ray")
    assert code == 2
    assert "--ray needs Ray, an optional extra: pip install -e '.[ray]'" in output
    assert not (tmp_path / "d").exists()  # nothing was written


class _Asked(Exception):
    pass


@pytest.mark.parametrize(
    ("options", "address", "jobs"),
    [
        (["--ray"], None, None),
        (["--ray", "--jobs", "3"], None, 3),
        (["--ray", "10.0.0.7:6379"], "10.0.0.7:6379", None),
        (["--ray", "10.0.0.7:6379", "--jobs", "2"], "10.0.0.7:6379", 2),
        (["--ray=ray://head:10001"], "ray://head:10001", None),
        (["--ray", "auto"], "auto", None),
    ],
)
def test_ray_takes_an_optional_address(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    options: list[str],
    address: str | None,
    jobs: int | None,
) -> None:
    from vrdemo.record import executors

    asked: list[tuple[str | None, int | None]] = []

    class Cluster:  # stops the command where it would connect, with what it was given
        def __init__(self, address: str | None, workers: int | None) -> None:
            asked.append((address, workers))

        def connect(self) -> bool:
            raise executors.RayUnavailable("stopped here")

    monkeypatch.setattr(executors, "RayCluster", Cluster)
    out = tmp_path / "d"
    for where in ("after", "before"):  # --ray last, or before --out
        args = ["pancake", "-n", "1", *options, "--out", str(out)]
        if where == "after":
            args = ["pancake", "-n", "1", "--out", str(out), *options]
        code, output = _run(*args)
        assert code == 2 and "stopped here" in output, output
    assert asked == [(address, jobs)] * 2
    assert not out.exists()


def test_ray_before_the_task_takes_the_task_as_its_address(tmp_path: Path) -> None:
    # as Click reads an option whose value may be left out; the error says what happened
    code, output = _run("--ray", "pancake", "-n", "1", "--out", str(tmp_path / "d"))
    assert code == 2
    assert "--ray took 'pancake' as its address, and TASK is missing" in " ".join(output.split())


def test_ray_address_is_no_option_any_more(tmp_path: Path) -> None:
    code, output = _run("pancake", "-n", "1", "--out", str(tmp_path), "--ray-address", "h:1")
    assert code == 2 and "No such option: --ray-address" in output
