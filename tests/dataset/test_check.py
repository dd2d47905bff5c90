"""`vrdemo check`: a recorded dataset passes; every file broken on purpose in a copy is named,
one line each, and the command exits 1.

Two sources: a dataset recorded here with this vrdemo (stamped: sizes, hashes, rows and page
checksums in its files) and data/sample with its stamps taken out (as vrdemo recorded before it
stamped files: tables, graphs and grids are still checked)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from short_task import record_short
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset import read_meta
from vrdemo.dataset.check import check_dataset
from vrdemo.dataset.errors import DatasetError
from vrdemo.dataset.stamps import STAMPED_FILES, file_sha256
from vrdemo.export import export_lerobot

SAMPLE = Path(__file__).resolve().parents[2] / "data" / "sample"
IRI = "http://vrdemo.org/kb/log#pancake_"
runner = CliRunner()


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> Path:
    # the pancake task cut to its first 60 physics steps (half a simulated second)
    return record_short(tmp_path_factory.mktemp("check") / "recorded", "pancake", 60, 3, 5)


def copy(source: Path, to: Path) -> Path:
    return Path(shutil.copytree(source, to, ignore=shutil.ignore_patterns(".vrdemo-cache")))


def episode(root: Path, index: int, scenario: str = "pancake") -> Path:
    return root / f"scenario={scenario}" / f"episode={index:06d}"


def check(root: Path, *options: str) -> tuple[int, list[str], str]:
    result = runner.invoke(app, ["check", str(root), *options])
    return result.exit_code, result.stdout.splitlines(), result.stderr


def test_the_recorder_stamps_every_file(recorded: Path) -> None:
    folder = episode(recorded, 0)
    meta = read_meta(folder / "meta.json")
    assert meta.files is not None and sorted(meta.files) == sorted(STAMPED_FILES)
    for name, stamp in meta.files.items():
        assert stamp.size == (folder / name).stat().st_size
        assert stamp.sha256 == file_sha256(folder / name)
    frames = pq.ParquetFile(folder / "frames.parquet").metadata
    assert meta.files["frames.parquet"].rows == frames.num_rows
    assert meta.files["events.ttl"].rows is None
    assert meta.meta_sha256 is not None


def test_a_recorded_dataset_passes(recorded: Path) -> None:
    code, lines, summary = check(recorded)
    assert (code, lines) == (0, [])
    assert summary.startswith(f"{recorded}: 3 episodes checked, all good, ")
    assert "MB hashed" in summary and "no file stamps" not in summary


def test_the_sample_passes() -> None:
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    code, lines, summary = check(SAMPLE)
    assert (code, lines) == (0, [])
    assert "episodes checked, all good" in summary


def flip(path: Path, count: int = 16) -> None:
    """``count`` bytes inverted in the middle of the file's data pages."""
    data = bytearray(path.read_bytes())
    start = len(data) // 3
    for i in range(start, start + count):
        data[i] ^= 0xFF
    path.write_bytes(bytes(data))


def rewrite(path: Path, change) -> None:  # type: ignore[no-untyped-def]
    table = pq.read_table(path)
    pq.write_table(change(table), path)


def test_every_broken_file_of_a_recorded_copy_is_named(recorded: Path, tmp_path: Path) -> None:
    root = copy(recorded, tmp_path / "broken")
    first, second, third = (episode(root, i) for i in range(3))
    flip(first / "frames.parquet")  # same size: only the hash sees it
    particles = second / "particles.parquet"
    particles.write_bytes(particles.read_bytes()[:-100])  # truncated
    shutil.copy(first / "events.ttl", second / "events.ttl")  # another episode's graph
    (third / "actions.parquet").unlink()
    code, lines, _ = check(root)
    assert code == 1
    changed = "content changed since it was recorded (SHA-256 "
    size = particles.stat().st_size
    assert [line.split(": ", 1) for line in lines] == [
        [str(first / "frames.parquet"), changed + lines[0].split(changed)[1]],
        [str(second / "events.ttl"), changed + lines[1].split(changed)[1]],
        [str(particles), f"{size} bytes, but meta.json records {size + 100}"],
        [str(third / "actions.parquet"), "missing (the episode is incomplete)"],
    ]
    code, lines, _ = check(root, "--no-hashes")  # then the graph's own content names it
    assert lines[1] == (
        f"{second / 'events.ttl'}: no knowrob:RobotExperiment {IRI}000001 (the iri of "
        "meta.json beside it): the event graph is another episode's or damaged"
    )


def test_an_edited_meta_json_is_named(recorded: Path, tmp_path: Path) -> None:
    root = copy(recorded, tmp_path / "edited")
    path = episode(root, 0) / "meta.json"
    meta = json.loads(path.read_text())
    meta["outcome"]["success"] = not meta["outcome"]["success"]  # a better story
    path.write_text(json.dumps(meta, indent=2))
    code, lines, _ = check(root)
    assert (code, lines) == (
        1,
        [f"{path}: meta_sha256: does not match the fields (was it edited?)"],
    )


def test_without_hashes_the_page_checksums_find_flipped_bytes(
    recorded: Path, tmp_path: Path
) -> None:
    root = copy(recorded, tmp_path / "flipped")
    frames = episode(root, 1) / "frames.parquet"
    flip(frames)
    code, lines, summary = check(root, "--no-hashes")
    assert code == 1 and "hashes not compared" in summary
    [line] = lines
    assert line.startswith(f"{frames}: a page does not read: ")
    assert "CRC" in line or "checksum" in line.lower()


def test_the_exports_refuse_a_flipped_page_too(recorded: Path, tmp_path: Path) -> None:
    root = copy(recorded, tmp_path / "flipped")
    frames = episode(root, 2) / "frames.parquet"
    flip(frames)
    with pytest.raises(DatasetError) as raised:
        export_lerobot(root, tmp_path / "le", scenario="pancake")
    assert str(raised.value).startswith(f"{frames}: a page does not read: ")
    assert not (tmp_path / "le").exists()


def test_readers_asked_to_verify_refuse_an_edit_only_the_hash_sees(
    recorded: Path, tmp_path: Path
) -> None:
    root = copy(recorded, tmp_path / "edited")
    events = episode(root, 1) / "events.ttl"
    text = events.read_text()
    events.write_text(text.replace('"make a pancake"', '"make a crepe!!"'))  # the same size
    rules = tmp_path / "q.dl"
    rules.write_text("?- rdf_has(Ep, knowrob:taskContext, T).\n")
    out = tmp_path / "all.nt"
    changed = f"error: {events}: content changed since it was recorded"
    for args in (["query", str(rules)], ["export", "triples", "--out", str(out)]):
        assert runner.invoke(app, [*args, "--data", str(root)]).exit_code == 0  # unnoticed
        result = runner.invoke(app, [*args, "--data", str(root), "--verify"])
        assert result.exit_code == 2 and result.stderr.startswith(changed), result.output
    assert "make a crepe!!" in out.read_text()  # what the unverified export took


@pytest.fixture
def sample_copy(tmp_path: Path) -> Path:
    """Four pancake episodes of data/sample without their stamps, as vrdemo recorded them
    before it stamped files (tables, graphs and grids are still checked)."""
    if not (SAMPLE / "dataset.json").is_file():
        pytest.skip("data/sample is not in this checkout")
    root = tmp_path / "sample"
    root.mkdir()
    info = json.loads((SAMPLE / "dataset.json").read_text()) | {"scenarios": ["pancake"]}
    (root / "dataset.json").write_text(json.dumps(info))
    for i in range(4):
        folder = Path(shutil.copytree(episode(SAMPLE, i), episode(root, i)))
        meta = json.loads((folder / "meta.json").read_text())
        for stamp in ("files", "meta_sha256"):
            meta.pop(stamp, None)
        (folder / "meta.json").write_text(json.dumps(meta, indent=2))
    return root


def test_every_broken_file_of_an_unstamped_copy_is_named(sample_copy: Path) -> None:
    root = sample_copy
    e0, e1, e2, e3 = (episode(root, i) for i in range(4))
    grid = len(pq.read_table(e0 / "frames.parquet", columns=["step"])["step"].unique())
    rewrite(e0 / "frames.parquet", lambda t: t.filter(pa.compute.not_equal(t["step"], 8)))
    rows = pq.ParquetFile(e0 / "frames.parquet").metadata.num_rows
    steps = json.loads((e0 / "meta.json").read_text())["steps"]
    end = pq.read_table(e3 / "actions.parquet", columns=["t"])["t"][-1].as_py()
    rewrite(e0 / "particles.parquet", lambda t: t.drop(["qw"]))
    (e1 / "meta.json").write_text("{not json")
    (e2 / "events.ttl").write_text("<a> <b> .\n")
    rewrite(e3 / "actions.parquet", lambda t: t.set_column(1, "t", pa.compute.add(t["t"], 0.5)))
    stray = root / "scenario=pancake" / "notes.txt"
    stray.write_text("kept here by mistake")
    (e3 / "frames.parquet.bak").write_bytes(b"")
    code, lines, summary = check(root)
    assert code == 1
    assert lines == [
        # what every reader of the table finds in its footer (the row count, the last t)
        f"{e0 / 'frames.parquet'}: {rows} rows, not the same number at each of the {grid} steps"
        f" of meta.json's grid (0 to {steps}, every 4)",
        f'{e0 / "particles.parquet"}: column "qw": missing',
        f"{e1 / 'meta.json'}: not valid JSON (Expecting property name enclosed in double quotes"
        " at line 1 column 2)",
        f"{e2 / 'events.ttl'}: not valid Turtle: " + lines[3].split("not valid Turtle: ")[1],
        f'{e3 / "actions.parquet"}: column "t": ends at {end + 0.5}, but meta.json\'s steps ×'
        f" physics.dt is {end}",
        f"{e3 / 'frames.parquet.bak'}: not an episode file (an episode holds meta.json, "
        "frames.parquet, actions.parquet, particles.parquet, events.ttl)",
        f"{stray}: not an episode folder (episode=<id>)",
    ]
    assert "3 episodes have no file stamps" in summary  # the fourth's meta.json is broken


def test_a_doubled_particle_a_lost_row_and_a_lost_model_are_named(sample_copy: Path) -> None:
    e0, e1, e2 = episode(sample_copy, 0), episode(sample_copy, 1), episode(sample_copy, 2)

    def doubled(table: pa.Table) -> pa.Table:
        particle = table["particle"].to_numpy().copy()
        particle[1] = particle[0]
        return table.set_column(3, "particle", pa.array(particle, pa.int32()))

    rewrite(e0 / "particles.parquet", doubled)
    # step 0 loses a link's row to step 4: the rows a footer counts hold, the grid does not
    rewrite(
        e1 / "frames.parquet",
        lambda t: pa.concat_tables([t.slice(1, 15), t.slice(8, 1), t.slice(16)]),
    )
    # every step loses the spatula's rows: the grid holds, the models do not
    rewrite(e2 / "frames.parquet", lambda t: t.filter(pa.compute.not_equal(t["model"], "spatula")))
    code, lines, _ = check(sample_copy)
    assert code == 1
    assert lines == [
        f"{e0 / 'particles.parquet'}: a particle appears twice in one step",
        f"{e1 / 'frames.parquet'}: step 0 has 7 rows, others 9",
        f"{e2 / 'frames.parquet'}: model spatula not logged (meta.json lists it)",
    ]


def test_an_unreadable_meta_json_is_named(
    sample_copy: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Simulated: the tests run as root, whom permission bits do not stop."""
    meta = episode(sample_copy, 2) / "meta.json"
    original = Path.read_text

    def read_text(path: Path, *args: Any, **kwargs: Any) -> str:
        if path == meta:
            raise PermissionError(13, "Permission denied", str(path))
        return original(path, *args, **kwargs)

    monkeypatch.setattr(Path, "read_text", read_text)
    report = check_dataset(sample_copy)
    assert [str(p) for p in report.problems] == [f"{meta}: cannot read: Permission denied"]


def test_no_dataset_is_one_line(tmp_path: Path) -> None:
    code, lines, _ = check(tmp_path / "nowhere")
    assert (code, lines) == (1, [f"{tmp_path / 'nowhere'}: no such dataset folder"])
