"""World files: the pydantic models of worlds/*.yaml and `load_world_spec`.

A world file names the physics settings, the table, the objects (shape, size, mass, friction,
ontology class, placement ranges on the table), the hand and the particle groups. A mistake in
the file raises `WorldFileError`, whose message names the file and the field, e.g.
``worlds/pancake.yaml: objects.spatula.mass: must be > 0``. docs/worlds.md describes the format.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

Vec3 = tuple[float, float, float]
Range = tuple[float, float]
Rgba = tuple[float, float, float, float]
PositiveFloat = Annotated[float, Field(gt=0)]


class WorldFileError(Exception):
    """A world file that cannot be read or does not validate: names the file and the field."""

    def __init__(self, file: str, field: str, message: str) -> None:
        self.file = file
        self.field = field
        self.message = message
        where = f"{file}: {field}: " if field else f"{file}: "
        super().__init__(where + message)

    def __reduce__(self) -> tuple[type[WorldFileError], tuple[str, str, str]]:
        # Picklable, so that an error in a worker process reaches the parent intact.
        return (WorldFileError, (self.file, self.field, self.message))


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Box(_Strict):
    """A box of full extents `size` at `offset` (turned by `rpy`) in the object frame."""

    type: Literal["box"]
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return self.size[0] * self.size[1] * self.size[2]

    def half_height(self) -> float:
        return self.size[2] / 2


class Cylinder(_Strict):
    """A cylinder along the object's z axis (before `rpy`)."""

    type: Literal["cylinder"]
    radius: PositiveFloat
    length: PositiveFloat
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return 3.141592653589793 * self.radius**2 * self.length

    def half_height(self) -> float:
        return self.length / 2


class Sphere(_Strict):
    type: Literal["sphere"]
    radius: PositiveFloat
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return 4.0 / 3.0 * 3.141592653589793 * self.radius**3

    def half_height(self) -> float:
        return self.radius


Primitive = Annotated[Box | Cylinder | Sphere, Field(discriminator="type")]


class Compound(_Strict):
    """Named primitive parts of one rigid body (a Bullet compound shape)."""

    type: Literal["compound"]
    parts: dict[str, Primitive] = Field(min_length=1)


Shape = Annotated[Box | Cylinder | Sphere | Compound, Field(discriminator="type")]


def shape_parts(shape: Box | Cylinder | Sphere | Compound) -> dict[str, Box | Cylinder | Sphere]:
    """The primitives of a shape by part name; a plain shape is one part named "base"."""
    if isinstance(shape, Compound):
        return dict(shape.parts)
    return {"base": shape}


def shape_bottom(shape: Box | Cylinder | Sphere | Compound) -> float:
    """Lowest z of the shape in its own frame (ignoring part rotations)."""
    return min(p.offset[2] - p.half_height() for p in shape_parts(shape).values())


class Placement(_Strict):
    """Where an object may stand: x, y (metres from the table-top centre) and yaw (radians) are
    drawn uniformly from these ranges per episode; z puts the object's bottom on the table."""

    x: Range
    y: Range
    yaw: Range = (0.0, 0.0)

    @model_validator(mode="after")
    def _ordered(self) -> Placement:
        for name in ("x", "y", "yaw"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name}: range low {lo} is above high {hi}")
        return self


class Cavity(_Strict):
    """The inside of a container (a box in the object frame) where its particles start."""

    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    offset: Vec3 = (0.0, 0.0, 0.0)


class ObjectSpec(_Strict):
    cls: str = Field(alias="class", pattern=r"^[A-Za-z_][\w-]*:[A-Za-z_][\w-]*$")
    shape: Shape
    mass: PositiveFloat
    fixed: bool = False
    friction: float = Field(default=0.6, ge=0)
    rolling_friction: float = Field(default=0.0, ge=0)
    restitution: float = Field(default=0.0, ge=0, le=1)
    color: Rgba = (0.7, 0.7, 0.7, 1.0)
    placement: Placement
    cavity: Cavity | None = None
    #: Point of the opening (in the object frame) that particles leave through, for containers.
    opening: Vec3 | None = None
    #: Point (object frame) where the demonstrators close the hand on the object.
    grasp: Vec3 | None = None

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ParticleGroupSpec(_Strict):
    cls: str = Field(alias="class", pattern=r"^[A-Za-z_][\w-]*:[A-Za-z_][\w-]*$")
    count: int = Field(gt=0)
    radius: PositiveFloat
    mass: PositiveFloat
    friction: float = Field(default=0.8, ge=0)
    rolling_friction: float = Field(default=0.001, ge=0)
    color: Rgba = (0.9, 0.8, 0.4, 1.0)
    container: str | None = None

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class TableSpec(_Strict):
    cls: str = Field(default="knowrob:Table", alias="class")
    size: tuple[PositiveFloat, PositiveFloat, PositiveFloat]
    friction: float = Field(default=0.6, ge=0)
    color: Rgba = (0.55, 0.4, 0.3, 1.0)

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class HandSpec(_Strict):
    """The gripper: a palm with two finger links on prismatic joints along the hand's y axis;
    the fingers point along the hand's -z axis."""

    cls: str = Field(default="knowrob:Hand", alias="class")
    start: Vec3
    palm_size: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = (0.04, 0.11, 0.03)
    finger_size: tuple[PositiveFloat, PositiveFloat, PositiveFloat] = (0.025, 0.012, 0.08)
    finger_open: PositiveFloat = 0.05
    finger_force: PositiveFloat = 15.0
    palm_mass: PositiveFloat = 0.4
    finger_mass: PositiveFloat = 0.05
    drive_force: PositiveFloat = 400.0
    friction: float = Field(default=1.0, ge=0)

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class PhysicsSpec(_Strict):
    dt: PositiveFloat = 1.0 / 240.0
    solver_iterations: int = Field(default=10, gt=0)
    gravity: float = -9.81
    #: contactBreakingThreshold for particles (DESIGN.md §3: the default 0.02 m costs ~10x).
    particle_contact_threshold: PositiveFloat = 0.001


class GraspAssistSpec(_Strict):
    """Attach an object to the hand while both fingers touch it and the grip is closing."""

    min_grip: float = Field(default=0.5, ge=0, le=1)
    release_after_steps: int = Field(default=6, gt=0)


class FlowAssistSpec(_Strict):
    """Particles of `group` that touch `surface` start colliding with each other (they spread)."""

    group: str
    surface: str
    check_every_steps: int = Field(default=2, gt=0)


class PancakeAssistSpec(_Strict):
    """Batter that has settled on `surface` sets into one pancake; the pancake rides on the
    `tool`'s `tool_part` while that blade is under it."""

    group: str
    surface: str
    tool: str
    tool_part: str
    check_every_steps: int = Field(default=12, gt=0)
    settle_speed: PositiveFloat = 0.05
    settle_time: PositiveFloat = 0.5
    min_particles: int = Field(default=10, gt=0)
    carry_max_tilt_deg: float = Field(default=60.0, gt=0, le=180)


class SpoonAssistSpec(_Strict):
    """Particles of `groups` resting on the `tool`'s `tool_part` upper face ride along until
    the head tilts past `release_tilt_deg`."""

    tool: str
    tool_part: str
    groups: tuple[str, ...]
    check_every_steps: int = Field(default=4, gt=0)
    release_tilt_deg: float = Field(default=35.0, gt=0, le=180)
    max_particles: int = Field(default=40, gt=0)


class PourAssistSpec(_Strict):
    """Particles of `group` leave their closed container through its opening at most
    `flow_rate` per second, and only as many as its tilt lets run out: none below
    `start_tilt_deg`, all at `full_tilt_deg`, in proportion between."""

    group: str
    flow_rate: PositiveFloat
    start_tilt_deg: float = Field(ge=0, le=180)
    full_tilt_deg: float = Field(ge=0, le=180)

    @model_validator(mode="after")
    def _ordered(self) -> PourAssistSpec:
        if self.full_tilt_deg <= self.start_tilt_deg:
            raise ValueError("full_tilt_deg: must be above start_tilt_deg")
        return self


class AssistsSpec(_Strict):
    grasp: GraspAssistSpec = GraspAssistSpec()
    flow: tuple[FlowAssistSpec, ...] = ()
    pour: tuple[PourAssistSpec, ...] = ()
    pancake: PancakeAssistSpec | None = None
    spoon: SpoonAssistSpec | None = None


class WorldSpec(_Strict):
    name: str
    physics: PhysicsSpec = PhysicsSpec()
    table: TableSpec
    hand: HandSpec
    objects: dict[str, ObjectSpec]
    particles: dict[str, ParticleGroupSpec] = {}
    assists: AssistsSpec = AssistsSpec()

    @model_validator(mode="after")
    def _references(self) -> WorldSpec:
        reserved = {"hand", "table"}
        for name in self.objects:
            if name in reserved:
                raise ValueError(f"objects.{name}: the name is reserved")
        for name, group in self.particles.items():
            if name in self.objects or name in reserved:
                raise ValueError(f"particles.{name}: the name is already an object's")
            if group.container is None:
                continue
            holder = self.objects.get(group.container)
            if holder is None:
                raise ValueError(f"particles.{name}.container: no object {group.container!r}")
            if holder.cavity is None:
                raise ValueError(
                    f"particles.{name}.container: object {group.container!r} has no cavity"
                )
        self._check_assist_references()
        return self

    def _check_assist_references(self) -> None:
        for i, flow in enumerate(self.assists.flow):
            if flow.group not in self.particles:
                raise ValueError(f"assists.flow.{i}.group: no particle group {flow.group!r}")
            if flow.surface not in self.objects:
                raise ValueError(f"assists.flow.{i}.surface: no object {flow.surface!r}")
        for i, pour in enumerate(self.assists.pour):
            poured = self.particles.get(pour.group)
            if poured is None:
                raise ValueError(f"assists.pour.{i}.group: no particle group {pour.group!r}")
            container = self.objects.get(poured.container or "")
            if container is None or container.opening is None:
                raise ValueError(
                    f"assists.pour.{i}.group: the container of {pour.group!r} has no opening"
                )
        pancake, spoon = self.assists.pancake, self.assists.spoon
        if pancake is not None:
            if pancake.group not in self.particles:
                raise ValueError(f"assists.pancake.group: no particle group {pancake.group!r}")
            for field in ("surface", "tool"):
                name = getattr(pancake, field)
                if name not in self.objects:
                    raise ValueError(f"assists.pancake.{field}: no object {name!r}")
            if pancake.tool_part not in shape_parts(self.objects[pancake.tool].shape):
                raise ValueError(f"assists.pancake.tool_part: no part {pancake.tool_part!r}")
        if spoon is not None:
            if spoon.tool not in self.objects:
                raise ValueError(f"assists.spoon.tool: no object {spoon.tool!r}")
            if spoon.tool_part not in shape_parts(self.objects[spoon.tool].shape):
                raise ValueError(f"assists.spoon.tool_part: no part {spoon.tool_part!r}")
            for group in spoon.groups:
                if group not in self.particles:
                    raise ValueError(f"assists.spoon.groups: no particle group {group!r}")

    def with_particle_counts(self, **counts: int) -> WorldSpec:
        """A copy with other particle counts (tests use tiny worlds)."""
        groups = {
            name: g.model_copy(update={"count": counts.get(name, g.count)})
            for name, g in self.particles.items()
        }
        return self.model_copy(update={"particles": groups})


def _number(value: Any) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


def _message(error: Any) -> str:
    kind = error["type"]
    ctx = error.get("ctx", {})
    if kind == "greater_than":
        return f"must be > {_number(ctx['gt'])}"
    if kind == "greater_than_equal":
        return f"must be >= {_number(ctx['ge'])}"
    if kind == "less_than_equal":
        return f"must be <= {_number(ctx['le'])}"
    if kind == "missing":
        return "required"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind == "string_pattern_mismatch":
        return "must be a CURIE like knowrob:Spatula"
    if kind == "union_tag_invalid":
        return f"unknown type {ctx.get('tag')!r} (expected one of {ctx.get('expected_tags')})"
    if kind == "value_error":
        return str(ctx.get("error", error["msg"]))
    return str(error["msg"])


def _field(loc: tuple[Any, ...]) -> str:
    # Discriminated unions put the tag ("box") into the location; it is not a field the user wrote.
    parts = [str(p) for p in loc if p not in ("box", "cylinder", "sphere", "compound")]
    return ".".join(parts)


def _split_value_error(message: str) -> tuple[str, str]:
    """Model validators raise 'field.path: message'; split it back into field and message."""
    head, sep, tail = message.partition(": ")
    if sep and " " not in head:
        return head, tail
    return "", message


def load_world_spec(path: str | Path) -> WorldSpec:
    """Read and validate a world file; raise WorldFileError naming the file and the field."""
    file = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise WorldFileError(file, "", f"cannot read: {exc.strerror}") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        raise WorldFileError(file, where, "not valid YAML") from None
    if not isinstance(data, dict):
        raise WorldFileError(file, "", "must be a mapping of world settings")
    try:
        return WorldSpec.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        field = _field(tuple(first["loc"]))
        message = _message(first)
        if first["type"] == "value_error":
            inner_field, message = _split_value_error(message)
            field = ".".join(p for p in (field, inner_field) if p)
        raise WorldFileError(file, field, message) from None
