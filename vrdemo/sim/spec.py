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
from pydantic import (
    BaseModel,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    model_validator,
)

# The limits of a world that builds and records in finite time: every number is finite (YAML's
# .inf and .nan are refused), and each kind of quantity has a range wide enough for any
# tabletop scene. Each bound is checked where the field is read, so an error names the field.
WORLDS = Path(__file__).resolve().parents[2] / "worlds"
"""The checkout's world files (worlds/*.yaml): what recording reads; a recorded episode is
read, drawn and replayed in the world its meta.json keeps (vrdemo.recorded_world)."""

MAX_LENGTH = 10.0
"""Metres: sizes, radii, offsets, placements and the hand's start (the table is ~1 m)."""
MAX_MASS = 1000.0
"""Kilograms, for an object, a hand part or a particle."""
MAX_FORCE = 1e6
"""Newtons, the hand's drive and grip."""
MAX_FRICTION = 100.0
MAX_DT = 0.1
"""Seconds per physics step (the worlds use 1/120 s; a tenth of a second already lets a
falling particle pass through the table)."""
MAX_GRAVITY = 100.0
MAX_ITERATIONS = 1000
MAX_CHECK_STEPS = 100_000
MAX_PARTICLES = 10_000
"""Particles of a world, all groups together. Each costs one PyBullet call per logged step
and a body in every contact query: 250 record at about 300 steps per second here, 10,000
at a few (docs/performance.md, "Recording")."""
MAX_FILE_NODES = 100_000
"""Values in a world file, YAML aliases counted as often as they are used (the worlds have
about 300): a file of aliases of aliases expands exponentially."""

Length = Annotated[float, Field(gt=0, le=MAX_LENGTH)]
Coordinate = Annotated[float, Field(ge=-MAX_LENGTH, le=MAX_LENGTH)]
Mass = Annotated[float, Field(gt=0, le=MAX_MASS)]
Force = Annotated[float, Field(gt=0, le=MAX_FORCE)]
Friction = Annotated[float, Field(ge=0, le=MAX_FRICTION)]
Share = Annotated[float, Field(ge=0, le=1)]
CheckSteps = Annotated[int, Field(gt=0, le=MAX_CHECK_STEPS)]
PositiveFloat = Annotated[float, Field(gt=0)]
Vec3 = tuple[Coordinate, Coordinate, Coordinate]
Size3 = tuple[Length, Length, Length]
Angles = tuple[float, float, float]
Range = tuple[Coordinate, Coordinate]
Rgba = tuple[Share, Share, Share, Share]
NAME_PATTERN = r"^[A-Za-z_][A-Za-z0-9_-]*$"
Name = Annotated[str, Field(pattern=NAME_PATTERN)]
"""An object's, particle group's or part's name: it becomes part of IRIs and file names."""
Curie = Annotated[str, Field(pattern=r"^[A-Za-z_][\w-]*:[A-Za-z_][\w-]*$")]
"""An ontology class, ``prefix:Local``."""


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
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Box(_Strict):
    """A box of full extents `size` at `offset` (turned by `rpy`) in the object frame."""

    type: Literal["box"]
    size: Size3
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Angles = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return self.size[0] * self.size[1] * self.size[2]

    def half_height(self) -> float:
        return self.size[2] / 2


class Cylinder(_Strict):
    """A cylinder along the object's z axis (before `rpy`)."""

    type: Literal["cylinder"]
    radius: Length
    length: Length
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Angles = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return 3.141592653589793 * self.radius**2 * self.length

    def half_height(self) -> float:
        return self.length / 2


class Sphere(_Strict):
    type: Literal["sphere"]
    radius: Length
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Angles = (0.0, 0.0, 0.0)

    def volume(self) -> float:
        return 4.0 / 3.0 * 3.141592653589793 * self.radius**3

    def half_height(self) -> float:
        return self.radius


Primitive = Annotated[Box | Cylinder | Sphere, Field(discriminator="type")]


class Compound(_Strict):
    """Named primitive parts of one rigid body (a Bullet compound shape)."""

    type: Literal["compound"]
    parts: dict[Name, Primitive] = Field(min_length=1)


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
    yaw: tuple[float, float] = (0.0, 0.0)

    @model_validator(mode="after")
    def _ordered(self) -> Placement:
        for name in ("x", "y", "yaw"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name}: range low {lo} is above high {hi}")
        return self


class Cavity(_Strict):
    """The inside of a container (a box in the object frame) where its particles start."""

    size: Size3
    offset: Vec3 = (0.0, 0.0, 0.0)


class ObjectSpec(_Strict):
    cls: Curie = Field(alias="class")
    shape: Shape
    mass: Mass
    fixed: bool = False
    friction: Friction = 0.6
    rolling_friction: Friction = 0.0
    restitution: Share = 0.0
    color: Rgba = (0.7, 0.7, 0.7, 1.0)
    placement: Placement
    cavity: Cavity | None = None
    #: Point of the opening (in the object frame) that particles leave through, for containers.
    opening: Vec3 | None = None
    #: Point (object frame) where the demonstrators close the hand on the object.
    grasp: Vec3 | None = None

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class ParticleGroupSpec(_Strict):
    cls: Curie = Field(alias="class")
    count: int = Field(gt=0, le=MAX_PARTICLES)
    radius: Length
    mass: Mass
    friction: Friction = 0.8
    rolling_friction: Friction = 0.001
    color: Rgba = (0.9, 0.8, 0.4, 1.0)
    container: str | None = None

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class TableSpec(_Strict):
    cls: Curie = Field(default="knowrob:Table", alias="class")
    size: Size3
    friction: Friction = 0.6
    color: Rgba = (0.55, 0.4, 0.3, 1.0)

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class HandSpec(_Strict):
    """The gripper: a palm with two finger links on prismatic joints along the hand's y axis;
    the fingers point along the hand's -z axis."""

    cls: Curie = Field(default="knowrob:Hand", alias="class")
    start: Vec3
    palm_size: Size3 = (0.04, 0.11, 0.03)
    finger_size: Size3 = (0.025, 0.012, 0.08)
    finger_open: Length = 0.05
    finger_force: Force = 15.0
    palm_mass: Mass = 0.4
    finger_mass: Mass = 0.05
    drive_force: Force = 400.0
    friction: Friction = 1.0

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)


class PhysicsSpec(_Strict):
    dt: float = Field(default=1.0 / 240.0, gt=0, le=MAX_DT)
    solver_iterations: int = Field(default=10, gt=0, le=MAX_ITERATIONS)
    gravity: float = Field(default=-9.81, ge=-MAX_GRAVITY, le=MAX_GRAVITY)
    #: contactBreakingThreshold for particles (docs/architecture.md "Physics facts": the
    #: default 0.02 m costs ~10x).
    particle_contact_threshold: Length = 0.001


class GraspAssistSpec(_Strict):
    """Attach an object to the hand while both fingers touch it and the grip is closing."""

    min_grip: Share = 0.5
    release_after_steps: CheckSteps = 6


class FlowAssistSpec(_Strict):
    """Particles of `group` that touch `surface` start colliding with each other (they spread)."""

    group: str
    surface: str
    check_every_steps: CheckSteps = 2


class PancakeAssistSpec(_Strict):
    """Batter that has settled on `surface` sets into one pancake; the pancake rides on the
    `tool`'s `tool_part` while that blade is under it."""

    group: str
    surface: str
    tool: str
    tool_part: str
    check_every_steps: CheckSteps = 12
    settle_speed: PositiveFloat = 0.05
    settle_time: PositiveFloat = 0.5
    min_particles: int = Field(default=10, gt=0, le=MAX_PARTICLES)
    carry_max_tilt_deg: float = Field(default=60.0, gt=0, le=180)


class SpoonAssistSpec(_Strict):
    """Particles of `groups` resting on the `tool`'s `tool_part` upper face ride along until
    the head tilts past `release_tilt_deg`."""

    tool: str
    tool_part: str
    groups: tuple[str, ...]
    check_every_steps: CheckSteps = 4
    release_tilt_deg: float = Field(default=35.0, gt=0, le=180)
    max_particles: int = Field(default=40, gt=0, le=MAX_PARTICLES)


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


class ObjectGoal(_Strict):
    """The object stands on the support's top face at the end (vrdemo.sim.outcome). (Not
    `on`: YAML reads a bare on as true.)"""

    object: str
    on_top_of: str
    #: At most this tilt (degrees) of the object's z axis from up; None: any.
    upright_within_deg: float | None = Field(default=None, gt=0, le=180)
    #: The hand must have let go of it.
    released: bool = True


class ParticleGoal(_Strict):
    """The share of a particle group over an object's top face (`on_top_of`) or inside its
    cavity (`inside`) at the end, held to `at_least` and/or `at_most`."""

    particles: str
    on_top_of: str | None = None
    inside: str | None = None
    at_least: Share | None = None
    at_most: Share | None = None

    @model_validator(mode="after")
    def _one_place_and_a_bound(self) -> ParticleGoal:
        if (self.on_top_of is None) == (self.inside is None):
            raise ValueError("give exactly one of on_top_of and inside")
        if self.at_least is None and self.at_most is None:
            raise ValueError("give at_least or at_most (or both)")
        return self


def _goal_kind(value: Any) -> str:
    given = value if isinstance(value, dict) else vars(value)
    return "particle-goal" if "particles" in given else "object-goal"


Goal = Annotated[
    Annotated[ObjectGoal, Tag("object-goal")] | Annotated[ParticleGoal, Tag("particle-goal")],
    Discriminator(_goal_kind),
]


class WorldSpec(_Strict):
    name: str
    #: What the person (or the episode's event graph) is told to do.
    instruction: str = Field(default="", max_length=500)
    physics: PhysicsSpec = PhysicsSpec()
    table: TableSpec
    hand: HandSpec
    objects: dict[Name, ObjectSpec]
    particles: dict[Name, ParticleGroupSpec] = {}
    assists: AssistsSpec = AssistsSpec()
    #: How the episode's outcome is measured, for a world with no task in vrdemo.sim.outcome:
    #: named goals, all of which must hold for success.
    outcome: dict[Name, Goal] = {}

    @model_validator(mode="after")
    def _references(self) -> WorldSpec:
        total = sum(group.count for group in self.particles.values())
        if total > MAX_PARTICLES:
            raise ValueError(f"particles: {total} in all, more than {MAX_PARTICLES}")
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
        self._check_goal_references()
        return self

    def _check_goal_references(self) -> None:
        for name, goal in self.outcome.items():
            where = f"outcome.{name}"
            if isinstance(goal, ObjectGoal):
                for field in ("object", "on_top_of"):
                    if getattr(goal, field) not in self.objects:
                        raise ValueError(f"{where}.{field}: no object {getattr(goal, field)!r}")
                continue
            if goal.particles not in self.particles:
                raise ValueError(f"{where}.particles: no particle group {goal.particles!r}")
            field = "on_top_of" if goal.on_top_of is not None else "inside"
            holder = getattr(goal, field)
            if holder not in self.objects:
                raise ValueError(f"{where}.{field}: no object {holder!r}")
            if goal.inside is not None and self.objects[goal.inside].cavity is None:
                raise ValueError(f"{where}.inside: object {goal.inside!r} has no cavity")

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


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _message(error: Any) -> str:
    kind = error["type"]
    ctx = error.get("ctx", {})
    if kind == "greater_than":
        return f"must be > {_number(ctx['gt'])}"
    if kind == "greater_than_equal":
        return f"must be >= {_number(ctx['ge'])}"
    if kind == "less_than_equal":
        return f"must be <= {_number(ctx['le'])}"
    if kind == "finite_number":
        return "must be a finite number"
    if kind in ("float_type", "float_parsing"):
        return f"must be a number, not {_shown(error.get('input'))}"
    if kind in ("int_type", "int_parsing", "int_from_float"):
        return f"must be a whole number, not {_shown(error.get('input'))}"
    if kind == "missing":
        return "required"
    if kind == "extra_forbidden":
        return "unknown field"
    if kind == "string_pattern_mismatch" and ctx.get("pattern") == NAME_PATTERN:
        return "not a name (letters, digits, _ and -, not starting with a digit or -)"
    if kind == "string_pattern_mismatch":
        return "must be a CURIE like knowrob:Spatula"
    if kind == "union_tag_invalid":
        return f"unknown type {ctx.get('tag')!r} (expected one of {ctx.get('expected_tags')})"
    if kind == "value_error":
        return str(ctx.get("error", error["msg"]))
    return str(error["msg"])


def _field(loc: tuple[Any, ...]) -> str:
    # Discriminated unions put the tag ("box") into the location; it is not a field the user wrote.
    # A dict key's own error ends in "[key]": the key is the field.
    tags = ("box", "cylinder", "sphere", "compound", "[key]", "object-goal", "particle-goal")
    parts = [str(p) for p in loc if p not in tags]
    return ".".join(parts)


def _split_value_error(message: str) -> tuple[str, str]:
    """Model validators raise 'field.path: message'; split it back into field and message."""
    head, sep, tail = message.partition(": ")
    if sep and " " not in head:
        return head, tail
    return "", message


def _count_values(data: Any) -> int:
    """The values of a loaded YAML document, each alias counted where it is used; stops
    counting past MAX_FILE_NODES (no recursion: YAML nests as deep as its composer lets it)."""
    count, stack = 0, [data]
    while stack and count <= MAX_FILE_NODES:
        value = stack.pop()
        count += 1
        if isinstance(value, dict):
            stack.extend(value.keys())
            stack.extend(value.values())
        elif isinstance(value, list):
            stack.extend(value)
    return count


def load_world_spec(path: str | Path) -> WorldSpec:
    """Read and validate a world file; raise WorldFileError naming the file and the field."""
    file = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise WorldFileError(file, "", f"cannot read: {exc.strerror}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise WorldFileError(
            file, f"line {line}", f"not UTF-8 text (byte {raw[exc.start]:#04x})"
        ) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}" if mark is not None else ""
        raise WorldFileError(file, where, "not valid YAML") from None
    except RecursionError:  # the YAML composer recurses once per level of nesting
        raise WorldFileError(file, "", "nested too deeply to be a world file") from None
    except ValueError as exc:  # a value YAML cannot make, e.g. an integer of 5,000 digits
        raise WorldFileError(file, "", f"not valid YAML: {exc}") from None
    return world_spec_from(data, file)


def world_spec_from(data: object, file: str) -> WorldSpec:
    """Validate a world read from ``file`` (a world file's YAML, or the world snapshot an
    episode's meta.json keeps); raise WorldFileError naming the file and the field."""
    if not isinstance(data, dict):
        raise WorldFileError(file, "", "must be a mapping of world settings")
    if _count_values(data) > MAX_FILE_NODES:
        raise WorldFileError(
            file, "", f"more than {MAX_FILE_NODES} values (YAML aliases counted as expanded)"
        )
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
