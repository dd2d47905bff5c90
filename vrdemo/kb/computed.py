"""Computed predicates: the "virtual knowledge base" of the paper.

They look like any predicate to a rule, but their answers are computed at query time from an
episode's raw data (vrdemo.kb.raw), never stored as symbols:

================================================  ==========================================
predicate                                         answer
================================================  ==========================================
``check_model_flip(Ep, Model, Start, End, Flip)``  ``@true`` if Model was turned over between
                                                  the two instants, else ``@false``
``pancake_roundness(Ep, Model, T, Roundness)``    PCA of the particles at T: middle over
                                                  largest eigenvalue, in [0, 1] (1: a circle)
``get_pancake_roundness/4``                       the same, under the paper's name
``pose_at(Ep, Model, T, Pose)``                   ``[X, Y, Z, QX, QY, QZ, QW]`` of the model
``trajectory(Ep, Model, Start, End, Points)``     ``[[T, X, Y, Z, QX, QY, QZ, QW], ...]``
``link_trajectory(Ep, Model, Link, S, E, Pts)``   the same for one link of a model
``particles_at(Ep, Group, T, Points)``            ``[[Id, X, Y, Z], ...]`` by particle id
``particle_count(Ep, Group, T, Count)``           how many particles (e.g. cheese on the pizza)
``coverage(Ep, on(G, S), T, Cell, Fraction)``      share of a round support's top covered by G
================================================  ==========================================

``Model`` is a name in the raw data (``batter``, ``spatula``: the frames' ``model`` or the
particles' ``group``), an individual of the episode's event graph, or a class (its one
individual in that episode). For particles, ``on(Group, Support)`` takes only the group's
particles that lie on the support (over its top face, near it: the pancake on the maker, not
the batter left in the bottle); check_model_flip chooses them at Start and follows
them by identity. Every input must be bound; an unbound one is an instantiation
error. Each predicate has a batched form: a query that asks for many episodes reads them all
in one DuckDB query (see Program.ask).

Flip is sign-safe: for a particle group it fits the rotation that carries the same particles
(by identity) from their positions at Start to those at End (Kabsch), and asks whether that
rotation turns the pancake's plane normal over (by more than 120 degrees); for a rigid model
it compares the direction of the model's own up axis at the two instants. Neither depends on
the arbitrary sign of an eigenvector.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from vrdemo.dataset import Disc, Episode, EpisodeNameError, Surface
from vrdemo.kb.raw import RawStore
from vrdemo.logic.errors import PrologError
from vrdemo.logic.values import Compound, to_term
from vrdemo.logic.writer import format_term

Answers = list[Sequence[Any]]


# -- geometry (numpy only; tested against synthetic particle sets) -----------------------
def roundness(points: np.ndarray) -> float | None:
    """Middle over largest eigenvalue of the covariance of (N, 3) points; None below 3."""
    if len(points) < 3:
        return None
    eigenvalues = np.linalg.eigvalsh(np.cov(points, rowvar=False))  # ascending
    largest = eigenvalues[2]
    return float(eigenvalues[1] / largest) if largest > 0 else None


def plane_normal(points: np.ndarray) -> np.ndarray:
    """The unit normal of the best-fit plane of centred points (sign arbitrary)."""
    # Only the 3 x 3 right singular vectors are used: the full N x N left ones would cost
    # O(N^2) memory and most of the time of a flip check.
    _, _, vt = np.linalg.svd(points - points.mean(axis=0), full_matrices=False)
    return vt[2]


def best_rotation(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """The proper rotation R that best maps centred ``before`` onto centred ``after``
    (Kabsch): the same particles, row by row."""
    p = before - before.mean(axis=0)
    q = after - after.mean(axis=0)
    u, _, vt = np.linalg.svd(p.T @ q)
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    return vt.T @ np.diag([1.0, 1.0, d]) @ u.T


TURNED_OVER = -0.5
"""Turned over: the normal (or up axis) turned by more than 120 degrees, its new direction's
cosine with the old one below -0.5 (a pancake left standing on its edge is not flipped)."""


MAX_GRID_SIDE = 2048
"""Cells along a side of coverage/5's grid at most: 2048 x 2048 cells take about 70 MB while
they are counted (a cell smaller than a particle says no more than one of a particle's size)."""


def grid_diameter(box: np.ndarray) -> float:
    """The diameter of the disc inscribed in a box's footprint (min xyz, max xyz)."""
    return float(min(box[3] - box[0], box[4] - box[1]))


def grid_side(box: np.ndarray, cell: float) -> int:
    """How many cells of side ``cell`` fit along the diameter of a box's disc."""
    return int(grid_diameter(box) // cell)


def disc_coverage(points: np.ndarray, box: np.ndarray, cell: float) -> float:
    """The share of a round support's top covered by points: the disc inscribed in the box's
    footprint is cut into square cells of side ``cell`` (those wholly inside the disc), and a
    cell is covered when at least one point lies over it. The grid has ``grid_side`` cells a
    side, which the caller keeps within MAX_GRID_SIDE."""
    centre = (box[:2] + box[3:5]) / 2
    radius = grid_diameter(box) / 2
    n = grid_side(box, cell)
    if n < 1:
        return 0.0
    edges = (np.arange(n + 1) - n / 2) * cell
    middles = (edges[:-1] + edges[1:]) / 2
    far = np.abs(middles) + cell / 2  # each cell's corner farthest from the centre, per axis
    inside = np.hypot(far[:, None], far[None, :]) <= radius
    local = points[:, :2] - centre
    hits, _, _ = np.histogram2d(local[:, 0], local[:, 1], bins=[edges, edges])
    return float(np.count_nonzero((hits > 0) & inside)) / max(1, int(np.count_nonzero(inside)))


def particles_flipped(before: np.ndarray, after: np.ndarray) -> bool:
    """Whether the rotation from ``before`` to ``after`` turns their plane's normal over."""
    normal = plane_normal(before)
    return float(normal @ (best_rotation(before, after) @ normal)) < TURNED_OVER


def rotation_matrix(quaternion: np.ndarray) -> np.ndarray:
    """The 3 x 3 rotation of an xyzw quaternion (columns: the body's axes in the world)."""
    x, y, z, w = quaternion / np.linalg.norm(quaternion)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def up_axis(quaternion: np.ndarray) -> np.ndarray:
    """The world direction of a body's local z axis, for an xyzw quaternion."""
    return rotation_matrix(quaternion)[:, 2]


def orientation_flipped(before: np.ndarray, after: np.ndarray) -> bool:
    return float(up_axis(before) @ up_axis(after)) < TURNED_OVER


# -- resolving a rule's arguments ----------------------------------------------------------
@dataclass(frozen=True)
class Target:
    """What a computed predicate reads: a particle group or a model, in an episode; for
    ``on(Group, Support)``, only the group's particles that lie on the support."""

    episode: Episode
    name: str
    is_group: bool
    support: str | None = None


ON_BELOW = 0.02
ON_ABOVE = 0.06
"""A particle lies *on* a support when it is over the support's top face in the table plane
and its height is within ON_BELOW under to ON_ABOVE over the face (metres). The face is the
one meta.json's ``surfaces`` names (the top of the object's first part, a disc or a
rectangle, in the object's frame: what the recorder's outcome measures "on the maker" on);
a support without one (recorded before surfaces were written, or not from a world file)
uses its bounding box: over the box, near the box's top."""


def support_face(episode: Episode, support: str) -> Surface | None:
    """The top face meta.json gives for ``support`` (validated when meta.json is read), or
    None."""
    return episode.meta.surfaces.get(support)


def on_face(points: np.ndarray, face: Surface, pose: np.ndarray | None) -> np.ndarray:
    """The rows of (N, 4) id-x-y-z points that lie on a support's face, the support at
    ``pose`` (x y z qx qy qz qw; None when it is not logged: no point lies on it)."""
    if pose is None:
        return points[:0]
    local = (points[:, 1:4] - pose[:3]) @ rotation_matrix(pose[3:7])
    dx, dy, dz = (local - np.asarray(face.centre)).T
    if isinstance(face, Disc):
        over = np.hypot(dx, dy) <= face.radius
    else:
        over = (np.abs(dx) <= face.half_size[0]) & (np.abs(dy) <= face.half_size[1])
    return points[over & (dz >= -ON_BELOW) & (dz <= ON_ABOVE)]


def on_support(points: np.ndarray, box: np.ndarray | None) -> np.ndarray:
    """The rows of (N, 4) id-x-y-z points that lie on a support's box (min xyz, max xyz)."""
    if box is None:
        return points[:0]
    low, high = box[:3], box[3:]
    x, y, z = points[:, 1], points[:, 2], points[:, 3]
    inside = (x >= low[0]) & (x <= high[0]) & (y >= low[1]) & (y <= high[1])
    return points[inside & (z >= high[2] - ON_BELOW) & (z <= high[2] + ON_ABOVE)]


class Computed:
    """The computed predicates of one knowledge base, bound to its raw store and to a function
    naming the models of an episode (from its event graph)."""

    def __init__(
        self,
        raw: Callable[[], RawStore],
        names: Callable[[Episode, Any], list[tuple[str, bool]]],
    ) -> None:
        self.raw = raw
        self.names = names  # (episode, model argument) -> [(raw name, is a particle group)]

    def episode(self, where: str, value: Any) -> Episode:
        """The episode ``Ep`` denotes: its IRI (what rdf_has gives), or any other of its
        names (``pancake_000003``, vrdemo.dataset's resolver); an unknown one is an
        existence error listing close matches."""
        raw = self.raw()
        name = atom_argument(value, where, "Ep")
        found = raw.episode(name)
        if found is not None:
            return found
        text = str.__str__(name)
        try:
            return raw.dataset.episode(text)
        except EpisodeNameError as error:
            message = error.message.replace(text, shown(value), 1)  # as the rule wrote it
            raise PrologError(
                "existence error",
                f"{where}: {message}",
                ("existence_error", "episode", to_term(value)),
            ) from None

    def target(self, where: str, ep: Any, model: Any) -> Target:
        what = model_argument(model, where)
        if isinstance(what, tuple):
            group = self.named(where, ep, what[0])
            support = self.named(where, ep, what[1])
            if not group.is_group or support.is_group:
                culprit, domain = (
                    (what[0], "particle_group") if not group.is_group else (what[1], "model")
                )
                raise PrologError(
                    "domain error",
                    f"{where}: on(Group, Support) takes a particle group and a model",
                    ("domain_error", domain, to_term(culprit)),
                )
            return Target(group.episode, group.name, True, support.name)
        return self.named(where, ep, what)

    def named(self, where: str, ep: Any, model: str) -> Target:
        episode = self.episode(where, ep)
        found = self.names(episode, model)
        if not found:
            raise PrologError(
                "existence error",
                f"{where}: episode {episode.name} has no model {model!r}",
                ("existence_error", "model", to_term(model)),
            )
        if len({name for name, _ in found}) > 1:
            names = ", ".join(sorted({name for name, _ in found}))
            raise PrologError(
                "domain error",
                f"{where}: {model!r} is more than one model here ({names})",
                ("domain_error", "unique_model", to_term(model)),
            )
        name, is_group = found[0]
        return Target(episode, name, is_group)

    def read_particles(self, reads: list[tuple[Target, float]]) -> list[np.ndarray]:
        """Particles of each target at each instant (id, x, y, z), on its support if it has
        one: two batched DuckDB queries at most, however many reads."""
        raw = self.raw()
        points = raw.particles_at([(t.episode, t.name, at) for t, at in reads])
        supported = [(i, t.support, at) for i, (t, at) in enumerate(reads) if t.support]
        faces = [support_face(reads[i][0].episode, support) for i, support, _ in supported]
        on_faces = [s for s, face in zip(supported, faces, strict=True) if face is not None]
        on_boxes = [s for s, face in zip(supported, faces, strict=True) if face is None]
        poses = raw.poses_at([(reads[i][0].episode, s, "base", at) for i, s, at in on_faces])
        for (i, _, _), face, pose in zip(on_faces, [f for f in faces if f], poses, strict=True):
            points[i] = on_face(points[i], face, pose)
        boxes = raw.boxes_at([(reads[i][0].episode, support, at) for i, support, at in on_boxes])
        for (i, _, _), box in zip(on_boxes, boxes, strict=True):
            points[i] = on_support(points[i], box)
        return points

    # -- the predicates, each in its batched form -----------------------------------------
    def flip(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "check_model_flip/5"
        targets = [self.target(where, ep, m) for ep, m, *_ in calls]
        times = [(seconds(s, where, "Start"), seconds(e, where, "End")) for _, _, s, e, _ in calls]
        groups = [i for i, t in enumerate(targets) if t.is_group]
        models = [i for i, t in enumerate(targets) if not t.is_group]
        flipped: dict[int, bool | None] = {}
        raw = self.raw()
        # The particles are chosen at Start (those on the support, if any) and followed by
        # identity to End, wherever they are then.
        starts = self.read_particles([(targets[i], times[i][0]) for i in groups])
        ends = raw.particles_at(
            [(targets[i].episode, targets[i].name, times[i][1]) for i in groups]
        )
        for n, i in enumerate(groups):
            before, after = starts[n], ends[n]
            common, a, b = np.intersect1d(before[:, 0], after[:, 0], return_indices=True)
            flipped[i] = (
                particles_flipped(before[a, 1:], after[b, 1:]) if len(common) >= 3 else None
            )
        poses = raw.poses_at(
            [
                (targets[i].episode, targets[i].name, "base", times[i][k])
                for i in models
                for k in (0, 1)
            ]
        )
        for n, i in enumerate(models):
            before_pose, after_pose = poses[2 * n], poses[2 * n + 1]
            flipped[i] = (
                None
                if before_pose is None or after_pose is None
                else orientation_flipped(before_pose[3:], after_pose[3:])
            )
        return [
            [] if flipped[i] is None else [(*call[:4], flipped[i])] for i, call in enumerate(calls)
        ]

    def roundness(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "pancake_roundness/4"
        targets = [self.group(where, ep, m) for ep, m, _, _ in calls]
        reads = self.read_particles(
            [(t, seconds(c[2], where, "T")) for t, c in zip(targets, calls, strict=True)]
        )
        answers: list[Answers] = []
        for call, points in zip(calls, reads, strict=True):
            value = roundness(points[:, 1:])
            answers.append([] if value is None else [(*call[:3], value)])
        return answers

    def particles(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "particles_at/4"
        targets = [self.group(where, ep, g) for ep, g, _, _ in calls]
        reads = self.read_particles(
            [(t, seconds(c[2], where, "T")) for t, c in zip(targets, calls, strict=True)]
        )
        return [
            [(*call[:3], [[int(r[0]), *map(float, r[1:])] for r in points])] if len(points) else []
            for call, points in zip(calls, reads, strict=True)
        ]

    def count(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "particle_count/4"
        targets = [self.group(where, ep, g) for ep, g, _, _ in calls]
        reads = self.read_particles(
            [(t, seconds(c[2], where, "T")) for t, c in zip(targets, calls, strict=True)]
        )
        return [[(*call[:3], len(points))] for call, points in zip(calls, reads, strict=True)]

    def coverage(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "coverage/5"
        targets = [self.group(where, ep, m) for ep, m, *_ in calls]
        for target, call in zip(targets, calls, strict=True):
            if target.support is None:
                raise PrologError(
                    "domain error",
                    f"{where} takes on(Group, Support), found {shown(call[1])}",
                    ("domain_error", "group_on_support", to_term(call[1])),
                )
        times = [seconds(c[2], where, "T") for c in calls]
        cells = [length(c[3], where, "Cell") for c in calls]
        reads = self.read_particles(list(zip(targets, times, strict=True)))
        boxes = self.raw().boxes_at(
            [(t.episode, t.support, at) for t, at in zip(targets, times, strict=True)]  # type: ignore[misc]
        )
        answers: list[Answers] = []
        for call, target, points, box, cell in zip(
            calls, targets, reads, boxes, cells, strict=True
        ):
            if box is None:
                answers.append([])
                continue
            side = grid_side(box, cell)
            if side > MAX_GRID_SIDE:
                least = grid_diameter(box) / MAX_GRID_SIDE
                raise PrologError(  # ISO's resource_error(memory): the grid would not fit
                    "resource error",
                    f"{where}: a Cell of {cell:g} m cuts the top of {target.support} into "
                    f"{side} x {side} cells, more than {MAX_GRID_SIDE} x {MAX_GRID_SIDE}: "
                    f"take a Cell of at least {least:.3g} m",
                    ("resource_error", "memory"),
                )
            answers.append([(*call[:4], disc_coverage(points[:, 1:], box, cell))])
        return answers

    def pose(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        where = "pose_at/4"
        targets = [self.model(where, ep, m) for ep, m, _, _ in calls]
        poses = self.raw().poses_at(
            [
                (t.episode, t.name, "base", seconds(c[2], where, "T"))
                for t, c in zip(targets, calls, strict=True)
            ]
        )
        return [
            [] if pose is None else [(*call[:3], [float(v) for v in pose])]
            for call, pose in zip(calls, poses, strict=True)
        ]

    def trajectory(self, calls: list[tuple[Any, ...]]) -> list[Answers]:
        return self.link_trajectory([(ep, m, "base", s, e, p) for ep, m, s, e, p in calls], 4)

    def link_trajectory(self, calls: list[tuple[Any, ...]], keep: int = 5) -> list[Answers]:
        where = "trajectory/5" if keep == 4 else "link_trajectory/6"
        targets = [self.model(where, ep, m) for ep, m, *_ in calls]
        reads = self.raw().trajectories(
            [
                (
                    t.episode,
                    t.name,
                    str.__str__(atom_argument(c[2], where, "Link")),
                    seconds(c[3], where, "Start"),
                    seconds(c[4], where, "End"),
                )
                for t, c in zip(targets, calls, strict=True)
            ]
        )
        answers: list[Answers] = []
        for call, points in zip(calls, reads, strict=True):
            inputs = call[:2] + call[3:5] if keep == 4 else call[:5]
            answers.append([(*inputs, points.tolist())])
        return answers

    def group(self, where: str, ep: Any, model: Any) -> Target:
        target = self.target(where, ep, model)
        if not target.is_group:
            raise PrologError(
                "domain error",
                f"{where}: {target.name} is not a particle group",
                ("domain_error", "particle_group", to_term(model)),
            )
        return target

    def model(self, where: str, ep: Any, model: Any) -> Target:
        target = self.target(where, ep, model)
        if target.is_group:
            raise PrologError(
                "domain error",
                f"{where}: {target.name} is a particle group: use particles_at/4",
                ("domain_error", "model", to_term(model)),
            )
        return target

    def predicates(self) -> list[tuple[str, str, tuple[str, ...], Callable[..., list[Answers]]]]:
        """(name, mode, argument names, batched function) of every computed predicate."""
        return [
            ("check_model_flip", "++++-", ("Ep", "Model", "Start", "End", "Flip"), self.flip),
            ("pancake_roundness", "+++-", ("Ep", "Model", "T", "Roundness"), self.roundness),
            ("get_pancake_roundness", "+++-", ("Ep", "Model", "T", "Roundness"), self.roundness),
            ("pose_at", "+++-", ("Ep", "Model", "T", "Pose"), self.pose),
            ("trajectory", "++++-", ("Ep", "Model", "Start", "End", "Points"), self.trajectory),
            (
                "link_trajectory",
                "+++++-",
                ("Ep", "Model", "Link", "Start", "End", "Points"),
                self.link_trajectory,
            ),
            ("particles_at", "+++-", ("Ep", "Group", "T", "Points"), self.particles),
            ("particle_count", "+++-", ("Ep", "Group", "T", "Count"), self.count),
            ("coverage", "++++-", ("Ep", "Model", "T", "Cell", "Fraction"), self.coverage),
        ]


def one_at_a_time(
    batched: Callable[[list[tuple[Any, ...]]], list[Answers]],
) -> Callable[..., Iterable[Sequence[Any]]]:
    """The single-call form of a batched predicate."""

    def call(*args: Any) -> Iterable[Sequence[Any]]:
        return batched([args])[0]

    return call


# -- a rule's arguments, checked before anything is read ---------------------------------
def atom_argument(value: Any, where: str, argument: str) -> str:
    """A name argument (an atom or an IRI: an episode, a link), else a type error."""
    if not isinstance(value, str):
        raise PrologError(
            "type error",
            f"{where}: {argument} must be an atom, found {shown(value)}",
            ("type_error", "atom", to_term(value)),
        )
    return value


def model_argument(value: Any, where: str) -> str | tuple[str, str]:
    """A model argument: a name, or ``on(Group, Support)`` of two names as a pair."""
    if isinstance(value, Compound) and value.name == "on" and len(value.args) == 2:
        group, support = value.args
        if isinstance(group, str) and isinstance(support, str):
            return group, support
        raise PrologError(
            "type error",
            f"{where}: on(Group, Support) takes two names, found {shown(value)}",
            ("type_error", "atom", to_term(group if not isinstance(group, str) else support)),
        )
    if isinstance(value, str):
        return value
    raise PrologError(
        "type error",
        f"{where}: the model must be an atom or on(Group, Support), found {shown(value)}",
        ("type_error", "atom", to_term(value)),
    )


def real(value: Any, where: str, argument: str, what: str, domain: str) -> float:
    """A number argument as a float: an integer beyond the float range is an infinity (it is
    later, or earlier, than every step; longer than every support), NaN is no value at all
    (``domain_error(Domain, nan)``)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PrologError(
            "type error",
            f"{where}: {argument} must be {what}, found {shown(value)}",
            ("type_error", "number", to_term(value)),
        )
    try:
        number = float(value)
    except OverflowError:
        number = math.inf if value > 0 else -math.inf
    if math.isnan(number):
        raise PrologError(
            "domain error",
            f"{where}: {argument} must be {what}, found nan",
            ("domain_error", domain, to_term(value)),
        )
    return number


def seconds(value: Any, where: str, argument: str) -> float:
    """An instant in the episode's simulation seconds (an infinity: before or after it all)."""
    return real(value, where, argument, "a number of seconds", "time")


POSITIVE_LENGTH = "positive_length"


def length(value: Any, where: str, argument: str) -> float:
    """A positive length in metres."""
    metres = real(value, where, argument, "a length in metres", POSITIVE_LENGTH)
    if metres <= 0:
        raise PrologError(
            "domain error",
            f"{where}: {argument} must be a positive length, found {shown(value)}",
            ("domain_error", POSITIVE_LENGTH, to_term(value)),
        )
    return metres


def shown(value: Any) -> str:
    """A rule's argument as the rule wrote it."""
    return format_term(to_term(value))
