"""A dataset part the user may not read: every command that reads it ends with an error naming
the folder or file, never a traceback, and never an answer that leaves the part out. A folder
the user may not write: every command that writes ends with an error naming it, before it has
read the dataset, and nothing is left in it.

For real: the commands run in a child process that permission bits stop. Root is not stopped
by them (its capabilities CAP_DAC_OVERRIDE and CAP_DAC_READ_SEARCH pass every check), so
when the tests run as root, as CI's do, the child runs without those two capabilities
(util-linux's ``setpriv``): then root meets permission bits as any user does, in Python's
opens and in those DuckDB and pyarrow make in C++ alike. Where neither is possible the test
skips and says why.

The child is this file run as a script: it makes each part unreadable in turn (the files are
root's own, so it may), runs every command in-process, puts the mode back and prints what
each command did as JSON (one interpreter start for all of them).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from every_command import EPISODE, commands, every_command, run, sample_dataset

DROP = ["--bounding-set", "-dac_override,-dac_read_search"]

# Each part, and the commands that need not read it (not run); all others must name it.
PARTS = {
    "scenario=pizza": (),
    EPISODE: (),
    f"{EPISODE}/meta.json": (),
    f"{EPISODE}/events.ttl": ("info", "render", "frames"),  # none reads an event graph
    f"{EPISODE}/frames.parquet": ("query", "events", "triples", "timeline"),  # graphs only
    f"{EPISODE}/particles.parquet": ("query", "events", "triples", "timeline"),
}
"""The commands are tests/every_command.py's, the studio's replays among them."""


WRITERS = ("events", "triples", "lerobot", "robomimic", "neem", "timeline", "shapes", "render",
           "frames")  # fmt: skip


def unprivileged() -> tuple[list[str] | None, str]:
    """The prefix that runs a child whom permission bits stop, or None and why not."""
    if os.geteuid() != 0:
        return [], ""
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        return None, "root reads every file, and setpriv (util-linux) is not here to drop that"
    return [setpriv, *DROP], ""


def stopped(prefix: list[str], tmp_path: Path) -> bool:
    """Whether a child run with ``prefix`` is refused a file of mode 000."""
    secret = tmp_path / "secret"
    secret.write_text("x")
    secret.chmod(0)
    try:
        code = f"open({str(secret)!r}).read()"
        return (
            subprocess.run([*prefix, sys.executable, "-c", code], capture_output=True).returncode
            != 0
        )
    finally:
        secret.chmod(0o644)


@pytest.fixture
def dataset(tmp_path: Path) -> Path:
    # unstamped, so that info reads the tables' footers too (of stamped tables it stats them)
    return sample_dataset(tmp_path / "D", stamped=False)


def test_what_the_user_may_not_read_or_write_is_named_by_every_command(
    dataset: Path, tmp_path: Path
) -> None:
    prefix, why = unprivileged()
    if prefix is None or not stopped(prefix, tmp_path):
        pytest.skip(why or "permission bits do not stop this process's children")
    scratch = tmp_path / "out"
    scratch.mkdir()
    request = {"root": str(dataset), "scratch": str(scratch), "parts": list(PARTS)}
    child = subprocess.run(
        [*prefix, sys.executable, __file__, json.dumps(request)],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parents[1],
        timeout=900,
    )
    assert child.returncode == 0, child.stderr[-3000:]
    results = json.loads(child.stdout.splitlines()[-1])
    wrong = []
    for name, (code, output, exception) in results.pop("read-only").items():
        refused = code == 2 and str(scratch / "read-only") in output
        if exception is not None or not (refused and "Permission denied" in output):
            wrong.append(("read-only", name, code, exception, output[-300:]))
    assert list((scratch / "read-only").iterdir()) == []
    for part in PARTS:
        denied = str(dataset / part)
        for name, (code, output, exception) in results[part].items():
            named = code in (1, 2) and denied in output and "Permission denied" in output
            if exception is not None or not named:
                wrong.append((part, name, code, exception, output[-300:]))
    assert wrong == [], "\n".join(map(str, wrong))


def run_denied(request: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """In the child: each part made unreadable in turn, every command run over the dataset;
    then every command that writes, into a folder it may not write."""
    root, scratch = Path(request["root"]), Path(request["scratch"])
    results: dict[str, dict[str, Any]] = {}
    for part in request["parts"]:
        path = root / part
        mode = path.stat().st_mode & 0o777
        path.chmod(0)
        try:
            results[part] = every_command(root, scratch, scratch, skip=PARTS[part])
        finally:
            path.chmod(mode)
    read_only = scratch / "read-only"
    read_only.mkdir(mode=0o555)
    writers = commands(root, scratch, read_only)
    results["read-only"] = {name: run(writers[name]) for name in WRITERS}
    return results


if __name__ == "__main__":
    print(json.dumps(run_denied(json.loads(sys.argv[1]))))
