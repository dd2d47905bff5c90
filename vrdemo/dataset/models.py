"""dataset.json and meta.json: their pydantic models, read and written only through here.

Every read checks the file's schema version (docs/dataset.md "Schema versions"): version 3 is
read as is; version 2, what vrdemo recorded before episodes carried their world and their
demonstrator, is read through :func:`migrate_meta_2`; any other version is refused with the
file, the version found and the versions this vrdemo reads. A meta.json of version 2 has no
``schema_version`` of its own (the dataset's dataset.json has it); from version 3 on every
meta.json says its version, so that an episode copied out of its dataset still reads.

Fields this vrdemo does not know are kept and ignored (``extra="allow"``): a reader of the same
schema version reads files that later versions of vrdemo enrich with optional fields.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Annotated, Any, Final, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from vrdemo.dataset.errors import DatasetError, validation_error

SCHEMA_VERSION = 3
"""The schema version this vrdemo writes: 3 adds to every meta.json its ``schema_version``,
the ``demonstrator``, and the resolved ``world`` with its ``world_sha256``; 2 added
actions.parquet; 1 is refused."""

Number = int | float  # kept as written: an int stays an int (the recorder's bytes must not move)
Vec3 = tuple[float, float, float]


class _Model(BaseModel):
    model_config = ConfigDict(extra="allow", frozen=True, populate_by_name=True)


# -- dataset.json ----------------------------------------------------------------------------
class DatasetInfo(_Model):
    """dataset.json: what the dataset is and which vrdemo recorded it."""

    name: str
    schema_version: int  # as on disk: 2 for a dataset recorded before version 3
    vrdemo_version: str
    scenarios: list[str]


# -- meta.json ---------------------------------------------------------------------------------
class Disc(_Model):
    """A level disc of ``radius`` at ``centre``, in the object's frame (metres)."""

    shape: Literal["disc"]
    centre: Vec3
    radius: Annotated[float, Field(gt=0)]


class Rectangle(_Model):
    """A level rectangle of half extents ``half_size`` (x, y) at ``centre``, object frame."""

    shape: Literal["rectangle"]
    centre: Vec3
    half_size: tuple[Annotated[float, Field(gt=0)], Annotated[float, Field(gt=0)]]


Surface = Annotated[Disc | Rectangle, Field(discriminator="shape")]
"""A support surface (meta.json ``surfaces``): the top face of an object's first part, what
particles lie *on* (docs/knowledge-base.md, ``on(Group, Support)``)."""


class ParticleGroup(_Model):
    cls: str = Field(alias="class")  # a class CURIE
    count: Annotated[int, Field(ge=0)]


class Physics(_Model):
    """The physics step and the three sampling grids (frames, particles, detection)."""

    dt: Annotated[float, Field(gt=0)]
    log_every_steps: Annotated[int, Field(ge=1)]
    log_rate_hz: float
    # Absent in episodes recorded before particles had their own grid (then: the frames').
    particle_log_every_steps: Annotated[int, Field(ge=1)] | None = None
    particle_log_rate_hz: float | None = None
    detect_every_steps: Annotated[int, Field(ge=1)]
    detect_rate_hz: float
    solver: dict[str, Number]  # PyBullet's engine parameters


class Demonstrator(_Model):
    """Who demonstrated: a scripted policy of a task, or a person on a device."""

    kind: Literal["scripted", "human"]
    task: str | None = None  # scripted: the task of vrdemo.demonstrators
    device: str | None = None  # human: the device that drove the hand
    # human: physics steps between two commands (the frame grid: actions.parquet has them all)
    control_every_steps: Annotated[int, Field(ge=1)] | None = None
    replay_of: str | None = None  # re-simulated by `vrdemo replay` from this episode's IRI

    @model_validator(mode="after")
    def _named(self) -> Demonstrator:
        if self.kind == "scripted" and not self.task:
            raise ValueError("task: a scripted demonstrator names its task")
        if self.kind == "human" and not self.device:
            raise ValueError("device: a human demonstrator names its device")
        return self


class FileStamp(_Model):
    """What the recorder wrote into one episode file (meta.json ``files``): its size in bytes,
    the SHA-256 of its content, and for a Parquet table its number of rows."""

    size: Annotated[int, Field(ge=0)]
    sha256: Annotated[str, Field(pattern=r"^[0-9a-f]{64}$")]
    rows: Annotated[int, Field(ge=0)] | None = None


class Platform(_Model):
    """The machine facts an episode's numbers depend on (docs/reproducibility.md; measured by
    vrdemo.record.machine): the same seed gives the same episode where `machine`, `libm`,
    `numpy` and `pybullet` agree; `system`, `libc` and `python` are for the reader."""

    machine: str
    system: str
    libc: str
    libm: str  # a digest of the C math library's results on fixed arguments
    python: str
    numpy: str
    pybullet: str


class EpisodeMeta(_Model):
    """meta.json (docs/dataset.md lists each field)."""

    schema_version: Literal[3]
    iri: str
    scenario: str
    episode: str
    index: Annotated[int, Field(ge=0)]
    seed: int
    base_seed: int
    instruction: str
    params: dict[str, Number]
    models: dict[str, str]
    surfaces: dict[str, Surface] = {}  # absent in episodes recorded before surfaces were
    particle_groups: dict[str, ParticleGroup]
    vrdemo_version: str
    platform: Platform | None = None  # absent in episodes recorded before it was written
    physics: Physics
    detection: dict[str, Number]
    steps: Annotated[int, Field(ge=0)]
    sim_seconds: Annotated[float, Field(ge=0)]
    events: dict[str, int]
    outcome: dict[str, Any]
    demonstrator: Demonstrator
    # The resolved world the episode was recorded in (the world file after defaults), and
    # world_digest() of it; absent when the scene was not built from a world file (and in
    # episodes of schema 2).
    world: dict[str, Any] | None = None
    world_sha256: str | None = None
    # The stamp of each of the other four files (absent in episodes recorded before vrdemo
    # wrote them): what vrdemo check and the readers compare the files with.
    files: dict[str, FileStamp] | None = None
    # world_digest() of this meta.json's own fields but this one: meta.json cannot hold its
    # own file hash, but it can hold the hash of what it says (vrdemo check compares it).
    meta_sha256: str | None = None
    # A live take: its simulated time over its wall time, pauses excluded (below 1 when the
    # machine could not keep up and the simulated clock slowed down).
    realtime_factor: Annotated[float, Field(gt=0)] | None = None

    @model_validator(mode="after")
    def _consistent(self) -> EpisodeMeta:
        if not isinstance(self.outcome.get("success"), bool):
            raise ValueError("outcome.success: missing or not true/false")
        if (self.world is None) != (self.world_sha256 is None):
            raise ValueError("world_sha256: given without world, or world without it")
        last_step = self.sim_seconds / self.physics.dt
        if not math.isfinite(last_step) or round(last_step) != self.steps:
            # the exports' end times come from sim_seconds, the tables' grid from steps and dt
            raise ValueError(
                f"sim_seconds: is {self.sim_seconds!r}, which is not step {self.steps} "
                f"(steps) of physics.dt {self.physics.dt!r}"
            )
        return self

    @property
    def success(self) -> bool:
        return bool(self.outcome["success"])


def world_digest(world: Mapping[str, Any]) -> str:
    """The SHA-256 of a world snapshot's canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(world, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


_TAGS = frozenset({"disc", "rectangle"})


# -- schema versions -----------------------------------------------------------------------------
def migrate_meta_2(meta: dict[str, Any]) -> dict[str, Any]:
    """A schema-2 meta.json as schema 3. Every schema-2 episode was recorded by a scripted
    demonstrator of its scenario's task (vrdemo had no other); it has no world snapshot, so
    readers that draw the world fall back to the checkout's worlds/ and say so."""
    rest = {key: value for key, value in meta.items() if key != "schema_version"}
    return {
        "schema_version": 3,
        **rest,
        "demonstrator": {"kind": "scripted", "task": meta.get("scenario")},
    }


META_MIGRATIONS: dict[int, Callable[[dict[str, Any]], dict[str, Any]]] = {
    2: migrate_meta_2,
    SCHEMA_VERSION: lambda meta: meta,
}
"""How a meta.json of each readable schema version becomes the current one."""


def readable(version: object) -> bool:
    return type(version) is int and version in META_MIGRATIONS


def refused_version(path: Path, version: object) -> DatasetError:
    others = " and ".join(str(v) for v in sorted(META_MIGRATIONS) if v != SCHEMA_VERSION)
    return DatasetError(
        path,
        f"{version!r}, but this vrdemo reads schema {SCHEMA_VERSION} (and {others} through a "
        "migration); read it with the vrdemo that recorded it",
        "schema_version",
    )


def read_json_object(path: Path) -> dict[str, Any]:
    """A JSON file whose top level is an object; anything else is a DatasetError."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DatasetError(path, "missing") from None
    except (OSError, UnicodeDecodeError) as error:
        raise DatasetError(
            path, f"cannot read: {getattr(error, 'strerror', None) or error}"
        ) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as error:
        where = f"line {error.lineno} column {error.colno}"
        raise DatasetError(path, f"not valid JSON ({error.msg} at {where})") from None
    if not isinstance(data, dict):
        raise DatasetError(path, f"not a JSON object (found {type(data).__name__})")
    return data


M = TypeVar("M", bound=BaseModel)


def validate(model: type[M], path: Path, data: Mapping[str, Any]) -> M:
    try:
        return model.model_validate(data)
    except ValidationError as error:
        raise validation_error(path, error, _TAGS) from None


def read_info(path: Path) -> DatasetInfo:
    """dataset.json, its schema version checked."""
    data = read_json_object(path)
    if "schema_version" not in data:
        raise DatasetError(path, "missing", "schema_version")
    if not readable(data["schema_version"]):
        raise refused_version(path, data["schema_version"])
    return validate(DatasetInfo, path, data)


def read_meta(path: Path, dataset_version: int = SCHEMA_VERSION) -> EpisodeMeta:
    """An episode's meta.json, its schema version checked and migrated to the current one.
    ``dataset_version`` is dataset.json's: the version of a meta.json that has none (2)."""
    data = read_json_object(path)
    if "schema_version" in data:
        version = data["schema_version"]
    elif dataset_version < 3:  # meta.json said its version from schema 3 on
        version = dataset_version
    else:
        raise DatasetError(path, "missing", "schema_version")
    if not readable(version):
        raise refused_version(path, version)
    return validate(EpisodeMeta, path, META_MIGRATIONS[version](data))


_LEADING_VERSION = re.compile(rb'\A\s*\{\s*"schema_version"\s*:\s*(-?\d+)')
_DUMPED: Final = b'{\n  "schema_version": '  # how every meta.json dump() writes begins
_STAMPS: Final = b'\n  "files": '  # its "files" field, a top-level key (nested ones indent more)
META_TAIL_BYTES: Final = 2048
"""How much of a meta.json's end is read for its stamps: ``files`` (about 700 bytes), then
``meta_sha256`` and, for a person's take, ``realtime_factor``."""
_JSON = json.JSONDecoder()


def check_version(path: Path, dataset_version: int) -> dict[str, int] | None:
    """Refuse a meta.json of a schema version this vrdemo does not read, from the first bytes
    of the file, where every meta.json vrdemo writes states it, and return the sizes its
    ``files`` stamps record (by file name; None when it stamps none) from its last bytes,
    where every meta.json vrdemo writes has them: opening a dataset checks every episode so,
    and learns what the readers compare each file's size with, without parsing (and
    validating) every meta.json. A file laid out otherwise is read whole, unless it is one of
    schema 2, which had neither a version of its own nor stamps."""
    try:  # two reads of one descriptor: a buffered file object costs more than the reads
        descriptor = os.open(path, os.O_RDONLY)
        try:
            head = os.pread(descriptor, 64, 0)
            end = os.fstat(descriptor).st_size
            tail = os.pread(descriptor, META_TAIL_BYTES, max(0, end - META_TAIL_BYTES))
        finally:
            os.close(descriptor)
    except OSError as error:
        raise DatasetError(path, f"cannot read: {error.strerror or error}") from None
    leading = _LEADING_VERSION.match(head)
    if leading is None:
        return stamped_sizes(read_meta(path, dataset_version)) if dataset_version >= 3 else None
    if not readable(int(leading[1])):
        raise refused_version(path, int(leading[1]))
    if head.startswith(_DUMPED):
        sizes = _sizes_in(tail) if end > META_TAIL_BYTES else _sizes_in(tail, whole=True)
        if sizes is None and end > META_TAIL_BYTES and _STAMPS not in path.read_bytes():
            return None  # stamps none (recorded before vrdemo stamped its files)
        if sizes is not None:
            return sizes or None
    return stamped_sizes(read_meta(path, dataset_version))


def _sizes_in(text: bytes, whole: bool = False) -> dict[str, int] | None:
    """The sizes of the ``files`` field in the end of a meta.json that dump() wrote; None when
    that end does not hold it whole ({} when ``whole``, the file, holds no such field)."""
    at = text.rfind(_STAMPS)
    if at < 0:
        return {} if whole else None
    try:
        files, _ = _JSON.raw_decode(text[at + len(_STAMPS) :].decode("utf-8"))
        sizes = {name: stamp["size"] for name, stamp in files.items()}
    except (ValueError, TypeError, KeyError, AttributeError):
        return None  # not as dump() writes it: meta.json is read whole
    if not all(type(size) is int and size >= 0 for size in sizes.values()):
        return None
    return sizes


def stamped_sizes(meta: EpisodeMeta) -> dict[str, int] | None:
    """The sizes meta.json's ``files`` stamps record, by file name (None: it stamps none)."""
    return None if meta.files is None else {name: s.size for name, s in meta.files.items()}


def dump(model: BaseModel) -> str:
    """A model as its file's text: two-space indented JSON, unknown fields kept, fields that
    are None left out."""
    data = model.model_dump(mode="json", by_alias=True, exclude_none=True)
    return json.dumps(data, indent=2) + "\n"
