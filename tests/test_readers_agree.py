"""A damaged episode file meets every command: each that reads the file stops with the line
`vrdemo check` prints for it (the same DatasetError, in the same words), never a traceback,
and never an answer or an export that leaves the episode out. (The commands that do not read
the file are not run: they would take most of the time.)

One damage at a time, in a copy of two episodes of data/sample without their file stamps (as
recorded before vrdemo stamped files): tables with a column missing, without rows, truncated,
off meta.json's step grid (their footer's rows, first and last steps);
an event graph copied from the other episode; and, in a copy with its stamps, a table whose
size is not its stamp's, an event graph of another recording of the same episode (only its
stamp tells) and one copied from the other episode (its stamp tells first).
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from every_command import EPISODE, OTHER, commands, every_command, sample_dataset

from vrdemo.dataset.check import check_dataset

TABLE_READERS = ("info", "query-raw", "lerobot", "robomimic", "neem", "shapes", "render", "frames")
READERS = {
    "frames.parquet": (*TABLE_READERS, "studio", "check"),
    "particles.parquet": (*TABLE_READERS, "studio", "check"),
    "actions.parquet": ("info", "lerobot", "robomimic", "check"),
    "events.ttl": ("query", "query-raw", "events", "triples", "lerobot", "robomimic", "neem",
                   "timeline", "shapes", "studio", "check"),
}  # fmt: skip
"""Which commands read each file of an episode (tests/every_command.py names them; ``studio``
is the studio's replays)."""


def rewrite(change: Callable[[pa.Table], pa.Table]) -> Callable[[Path], None]:
    return lambda path: pq.write_table(change(pq.read_table(path)), path)


def later(table: pa.Table) -> pa.Table:
    """Every row a step later (its time kept)."""
    return table.set_column(0, "step", pa.compute.add(table["step"], pa.scalar(4, pa.int32())))


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


def append(path: Path) -> None:
    path.write_bytes(path.read_bytes() + b"\0" * 64)


def copy_other(path: Path) -> None:
    shutil.copy(path.parents[2] / OTHER / path.name, path)


def another_recording(path: Path) -> None:
    """The event graph of another recording of the same episode: it names the episode's IRI
    and parses, so only its stamp tells (here: one statement more)."""
    iri = json.loads(path.with_name("meta.json").read_text())["iri"]
    comment = "<http://www.w3.org/2000/01/rdf-schema#comment>"
    path.write_text(path.read_text() + f'\n<{iri}> {comment} "recorded again" .\n')


DAMAGES = {
    "frames-without-qw": ("frames.parquet", rewrite(lambda t: t.drop(["qw"])), False),
    "frames-without-rows": ("frames.parquet", rewrite(lambda t: t.slice(0, 0)), False),
    "particles-truncated": ("particles.parquet", truncate, False),
    "actions-without-grip": ("actions.parquet", rewrite(lambda t: t.drop(["grip"])), False),
    # the step grids, as meta.json gives them: the footer's rows and its first and last steps
    "frames-cut-short": ("frames.parquet", rewrite(lambda t: t.slice(0, t.num_rows - 8)), False),
    "actions-a-step-late": ("actions.parquet", rewrite(later), False),
    "events-of-another-episode": ("events.ttl", copy_other, False),
    "frames-longer-than-stamped": ("frames.parquet", append, True),
    "events-of-another-recording": ("events.ttl", another_recording, True),
    "events-of-another-episode-stamped": ("events.ttl", copy_other, True),
}


@pytest.fixture
def dataset(tmp_path: Path, request: pytest.FixtureRequest) -> Path:
    """tests/every_command.py's dataset; stamped when the damage asks for it."""
    root = sample_dataset(tmp_path / "D", stamped=request.param)
    assert check_dataset(root).problems == []
    return root


@pytest.mark.parametrize(
    "name, dataset",
    [(name, stamped) for name, (_, _, stamped) in DAMAGES.items()],
    indirect=["dataset"],
)
def test_every_reader_of_a_damaged_file_says_what_vrdemo_check_says(
    name: str, dataset: Path, tmp_path: Path
) -> None:
    file, damage, _ = DAMAGES[name]
    path = dataset / EPISODE / file
    damage(path)
    [problem] = check_dataset(dataset).problems
    assert problem.path == path
    said = str(problem)
    scratch = tmp_path / "out"
    scratch.mkdir()
    wrong = []
    others = {*commands(dataset, scratch, scratch), "studio"} - set(READERS[file])
    for command, outcome in every_command(dataset, scratch, scratch, skip=others).items():
        code, output, exception = outcome
        if exception is not None or code not in (1, 2) or said not in output:
            wrong.append((command, code, exception, output[-400:]))
    assert wrong == [], f"vrdemo check: {said}\n" + "\n".join(map(str, wrong))
