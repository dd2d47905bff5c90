"""`vrdemo replay` (and the replay device given a recorded episode) reads a take's
actions.parquet as every reader of a table does: a file that is not the one meta.json stamps,
or off its step grid, is refused with the line `vrdemo check` prints for it, before anything
is re-simulated (the commands were read unchecked: a rewritten file replayed other commands)."""

from __future__ import annotations

from pathlib import Path

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest
from cup_take import cup_take
from every_command import unstamp
from typer.testing import CliRunner

from vrdemo.cli import app
from vrdemo.dataset import DatasetError
from vrdemo.dataset.check import check_dataset
from vrdemo.devices.replay import Targets


@pytest.fixture(scope="module")
def take(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return cup_take(tmp_path_factory.mktemp("cup") / "takes")


def damaged(take: Path, tmp: Path, stamped: bool) -> tuple[Path, Path, str]:
    """A copy of the take's dataset whose actions.parquet opens the hand half as far (a file
    of the recorder's schema, another content); returns the dataset, the file and what
    vrdemo check says of it."""
    import shutil

    root = Path(shutil.copytree(take.parents[1], tmp / "D"))
    folder = root / take.relative_to(take.parents[1])
    if not stamped:
        unstamp(folder)
    actions = folder / "actions.parquet"
    table = pq.read_table(actions)
    grip = table.schema.get_field_index("grip")
    if stamped:
        halved = pc.multiply(table["grip"], pa.scalar(0.5, pa.float32()))
        table = table.set_column(grip, "grip", halved)
    else:
        table = table.slice(0, table.num_rows - 1)  # the last command lost
    pq.write_table(table, actions)
    [problem] = check_dataset(root).problems
    assert problem.path == actions
    return root, actions, str(problem)


@pytest.mark.parametrize("stamped", [True, False], ids=["stamped", "unstamped"])
def test_replay_refuses_what_check_refuses(take: Path, tmp_path: Path, stamped: bool) -> None:
    root, _, said = damaged(take, tmp_path, stamped)
    out = tmp_path / "again"
    result = CliRunner().invoke(
        app, ["replay", "-d", str(root), "--episode", "cup_000000", "--out", str(out)]
    )
    assert result.exit_code == 2, result.output
    assert said in result.output
    assert not (out / "scenario=cup").exists() or not any((out / "scenario=cup").iterdir())


def test_the_replay_device_reads_an_episodes_actions_checked(take: Path, tmp_path: Path) -> None:
    _, actions, said = damaged(take, tmp_path, stamped=True)
    for given in (actions, actions.parent):
        path = given if given.is_file() else given / "actions.parquet"
        with pytest.raises(DatasetError) as raised:
            Targets.read(path)
        assert str(raised.value) == said
    # a Parquet file of targets outside any dataset is read as it is
    loose = tmp_path / "targets.parquet"
    pq.write_table(pq.read_table(take / "actions.parquet"), loose)
    assert Targets.read(loose).last_step > 0
