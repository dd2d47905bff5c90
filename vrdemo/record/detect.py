"""Event detection from PyBullet contact points and particle positions.

The world is sampled every `period` steps (thresholds.detect_rate_hz). Each sample records
which relations hold at that instant:

- touching: a contact point (distance <= contact_max_distance_m) between two objects,
  where an object is a model or a whole particle group;
- supporting: a touching contact whose normal is near vertical, naming the upper and the
  lower object (never the hand: what it holds is a grasp, not a support);
- grasping: both finger links of the hand touch the same model;
- particle translation: particles that were held by a container (inside its bounding
  box) or carried by a tool (resting on it) and are now clearly outside it.

At the end the sampled truth values become debounced intervals (vrdemo.record.intervals),
and the intervals become events (vrdemo.record.events). Contacts are queried per model
(`getContactPoints(bodyA=...)`, cheap) and never per particle, so contacts between two
particle groups are not seen; model-particle contacts are.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from vrdemo.dataset import vocabulary as vocab
from vrdemo.record import events as ev
from vrdemo.record.intervals import Interval, debounce, runs
from vrdemo.record.readout import Readout
from vrdemo.record.thresholds import Thresholds
from vrdemo.record.world_api import WorldLike
from vrdemo.sim.bullet import pb as p


@dataclass
class _Sample:
    """What one sample found, before it is appended to the episode's sample lists."""

    touching: set[tuple[str, str]] = field(default_factory=set)
    supporting: set[tuple[str, str]] = field(default_factory=set)
    fingers: dict[str, set[int]] = field(default_factory=lambda: defaultdict(set))
    carried: dict[str, set[tuple[str, int]]] = field(default_factory=lambda: defaultdict(set))
    # (model, group) -> bodies of the group's particles touching the model
    touched_particles: dict[tuple[str, str], set[int]] = field(default_factory=dict)


FREE = -1  # holder code of a particle held by nothing
ON_TOOL = -1  # particle index standing for "every particle of the group within the tool's box"


class EventDetector:
    def __init__(
        self, world: WorldLike, readout: Readout, thresholds: Thresholds, tools: Iterable[str]
    ) -> None:
        self._world = world
        self._readout = readout
        self._th = thresholds
        self.period = max(1, round(1.0 / (thresholds.detect_rate_hz * world.dt)))
        self._models = sorted(world.models)
        self._groups = sorted(world.particle_groups)
        self._owner: dict[int, str] = {m.body_id: name for name, m in world.models.items()}
        self._particle: dict[int, tuple[str, int]] = {}
        for name, group in world.particle_groups.items():
            for index, body in enumerate(group.body_ids):
                self._owner[body] = name
                self._particle[body] = (name, index)
        self._group_names = set(self._groups)
        self._tools = sorted(t for t in tools if t in world.models)
        # Constant for the episode, looked up once rather than at every sample.
        self._client = world.client
        self._model_bodies = [(name, world.models[name].body_id) for name in self._models]
        self._group_bodies = [
            (name, frozenset(world.particle_groups[name].body_ids)) for name in self._groups
        ]
        self._particle_bodies = frozenset(self._particle)
        self._hand = world.hand.model
        self._finger_links = frozenset(world.hand.finger_links)
        self._tool_set = set(self._tools)
        self._near = thresholds.contact_max_distance_m
        self._up = thresholds.support_normal_min_z
        self._holders = {name: self._holders_of(name) for name in self._groups}
        self._margins = {
            name: thresholds.leave_margin_radii * g.radius
            for name, g in world.particle_groups.items()
        }
        self._held = {
            name: np.full(len(g.body_ids), FREE, dtype=np.int32)
            for name, g in world.particle_groups.items()
        }
        # How many particles each holder code holds, and (at FREE, the last item) how many
        # are free: kept up to date with `_held`, so that a holder that holds none is not
        # tested for particles leaving it, nor a container for taking in when none are free.
        self._held_counts = {
            name: [0] * len(self._holders[name]) + [len(g.body_ids)]
            for name, g in world.particle_groups.items()
        }
        self._touching: dict[tuple[str, str], list[int]] = defaultdict(list)
        # (model, group) -> [(step, bodies of the group's particles touching the model)]
        self._touched_particles: dict[tuple[str, str], list[tuple[int, set[int]]]] = defaultdict(
            list
        )
        self._supporting: dict[tuple[str, str], list[int]] = defaultdict(list)
        self._grasping: dict[str, list[int]] = defaultdict(list)
        # (group, holder) -> (step, indices of the particles that left in the period before)
        self._leaving: dict[tuple[str, str], list[tuple[int, np.ndarray]]] = defaultdict(list)

    def _holders_of(self, group: str) -> list[str]:
        container = self._world.particle_groups[group].container
        first = [container] if container in self._world.models else []
        return first + [t for t in self._tools if t != container]

    def due(self) -> bool:
        return self._world.step_index % self.period == 0

    def sample(self) -> None:
        """Record the relations that hold at the current step."""
        step = self._world.step_index
        now = _Sample()
        for name, body in self._model_bodies:
            self._sample_contacts(name, body, now)
        for pair in now.touching:
            self._touching[pair].append(step)
        for pair, particles in now.touched_particles.items():
            self._touched_particles[pair].append((step, particles))
        for pair in now.supporting:
            self._supporting[pair].append(step)
        for model, links in now.fingers.items():
            if len(links) == 2:
                self._grasping[model].append(step)
        for group in self._groups:
            self._sample_particles(group, step, now.carried)

    def _sample_contacts(self, name: str, body: int, now: _Sample) -> None:
        contacts = p.getContactPoints(bodyA=body, physicsClientId=self._client)
        if not contacts:
            return
        near, up, down = self._near, self._up, -self._up
        # One pass over the points (hundreds where a pile of particles lies on a model).
        # The normal on B (c[7]) points from B towards A, this model.
        touching: set[int] = set()
        above: set[int] = set()  # bodies resting on this model
        below: set[int] = set()  # bodies this model rests on
        touches, rests_on_this, this_rests_on = touching.add, above.add, below.add
        for c in contacts:
            if c[8] <= near:
                other = c[2]
                if other != body:
                    touches(other)
                    z = c[7][2]
                    if z <= down:
                        rests_on_this(other)
                    elif z >= up:
                        this_rests_on(other)
        if not touching:
            return
        # Particle bodies are sorted into their groups with set operations; the few others
        # (models, a fused body) are named one by one.
        owner, owner_of = self._owner, self._world.owner_of
        names = {
            b: owner[b] if b in owner else owner_of(b) for b in touching - self._particle_bodies
        }
        particles_of: dict[str, set[int]] = {}
        if len(names) < len(touching):
            for group, bodies in self._group_bodies:
                if mine := touching & bodies:
                    particles_of[group] = mine
        for o in (*names.values(), *particles_of):
            now.touching.add((name, o) if name < o else (o, name))
        hand = self._hand
        if name != hand:
            # The hand holds (GraspingSomething) rather than supports: a tilted bottle lies
            # on a finger without resting on the hand.
            if above:
                for o in _owners(above, names, particles_of):
                    if o != hand:
                        now.supporting.add((o, name))
            if below:
                for o in _owners(below, names, particles_of):
                    if o != hand:
                        now.supporting.add((name, o))
        groups = self._group_names
        if name in self._tool_set:
            for b in above:
                if b in self._particle:
                    now.carried[name].add(self._particle[b])
                elif names[b] in groups:
                    # A fused body stands for all of its group's particles on the tool.
                    now.carried[name].add((names[b], ON_TOOL))
        for b, group in names.items():
            if group in groups:
                # A fused body (the set pancake): its particles near the contact points.
                touched = self._fused_particles_at(body, b, group)
                particles_of[group] = particles_of.get(group, set()) | touched
        for group, touched in particles_of.items():
            now.touched_particles[(name, group)] = touched  # this model's only sample
        if name == hand:
            # A second pass over the hand's few points costs less than a finger test in the
            # first pass over every model's points.
            fingers, models = self._finger_links, self._world.models
            for c in contacts:
                if c[8] <= near and c[3] in fingers and c[2] != body:
                    held = names.get(c[2], "")  # a particle is no model
                    if held in models:
                        now.fingers[held].add(c[3])

    def _fused_particles_at(self, body: int, fused: int, group: str) -> set[int]:
        """The bodies of a fused group's particles near its contact points with this model."""
        contacts = p.getContactPoints(bodyA=body, bodyB=fused, physicsClientId=self._client)
        if not contacts:
            return set()
        points = np.array([c[6] for c in contacts])  # positions on the fused body
        positions = self._readout.particle_poses(group)[:, :3]
        reach = self._th.leave_margin_radii * self._world.particle_groups[group].radius
        gaps = np.linalg.norm(positions[:, None, :] - points[None, :, :], axis=2)
        bodies = self._world.particle_groups[group].body_ids
        return {bodies[i] for i in np.flatnonzero(gaps.min(axis=1) <= reach)}

    def _sample_particles(
        self, group: str, step: int, carried: dict[str, set[tuple[str, int]]]
    ) -> None:
        holders, held, counts = self._holders[group], self._held[group], self._held_counts[group]
        if not holders or not len(held):
            return  # nothing to hold, or nothing to be held (and no box to make of it)
        positions = self._readout.particle_poses(group)[:, :3]
        margin = self._margins[group]
        container = self._world.particle_groups[group].container
        # The group's own box first: where it settles the matter (a group sitting in its
        # bowl, or lying far from it), no per-particle test is needed.
        spread = [positions.min(axis=0).tolist(), positions.max(axis=0).tolist()]
        for code, holder in enumerate(holders):
            box: np.ndarray | None = None
            outside: np.ndarray | None = None
            if counts[code]:
                box = self._readout.model_aabb(holder)
                if not _within(spread, box.tolist(), margin):
                    outside = _outside(positions, box, margin)
                    self._release(group, holder, code, step, outside)
            if holder == container:
                if not counts[FREE]:
                    continue  # none to take in
                box = self._readout.model_aabb(holder) if box is None else box
                if _apart(spread, box.tolist()):
                    continue
                low, high = box
                inside = np.all((positions >= low) & (positions <= high), axis=1)
                self._take(group, code, inside)
            else:
                riding = {index for g, index in carried.get(holder, ()) if g == group}
                if not riding:
                    continue  # the tool carries none of the group now (the usual case)
                if ON_TOOL in riding:
                    if outside is None:
                        box = self._readout.model_aabb(holder) if box is None else box
                        outside = _outside(positions, box, margin)
                    on_tool = ~outside
                else:
                    on_tool = np.zeros(len(held), dtype=bool)
                riding.discard(ON_TOOL)
                if riding:
                    on_tool[np.array(sorted(riding), dtype=np.int64)] = True
                self._take(group, code, on_tool)

    def _release(self, group: str, holder: str, code: int, step: int, outside: np.ndarray) -> None:
        """The holder's particles that are outside it now leave it (become free)."""
        held, counts = self._held[group], self._held_counts[group]
        leaving = outside if counts[code] == len(held) else (held == code) & outside
        if leaving.any():
            indices = np.flatnonzero(leaving)
            self._leaving[(group, holder)].append((step, indices))
            held[leaving] = FREE
            counts[code] -= len(indices)
            counts[FREE] += len(indices)

    def _take(self, group: str, code: int, where: np.ndarray) -> None:
        """The free particles where the mask is set are now held by holder `code`."""
        held, counts = self._held[group], self._held_counts[group]
        taken = (held == FREE) & where
        number = int(np.count_nonzero(taken))
        if number:
            held[taken] = code
            counts[FREE] -= number
            counts[code] += number

    def events(self, last_step: int) -> list[ev.Event]:
        """All debounced events of the episode, in a fixed order."""
        found: list[ev.Event] = []
        for (a, b), steps in self._touching.items():
            for i in self._intervals(steps, last_step):
                counts = self._touching_counts(a, b, i)
                found.append(ev.Event(i.start, i.end, vocab.TOUCHING, _in_contact(a, b), counts))
        for (upper, lower), steps in self._supporting.items():
            roles = (
                *_in_contact(upper, lower),
                (vocab.IS_SUPPORTED, upper),
                (vocab.IS_SUPPORTING, lower),
            )
            for i in self._intervals(steps, last_step):
                found.append(ev.Event(i.start, i.end, vocab.SUPPORTING, roles))
        hand = self._world.hand.model
        for model, steps in self._grasping.items():
            roles = ((vocab.OBJECT_ACTED_ON, model), (vocab.PERFORMED_BY, hand))
            for i in self._intervals(steps, last_step):
                found.append(ev.Event(i.start, i.end, vocab.GRASPING, roles))
        for (group, holder), samples in self._leaving.items():
            found.extend(self._translations(group, holder, samples))
        return sorted(found)

    def _touching_counts(self, a: str, b: str, interval: Interval) -> tuple[tuple[str, int], ...]:
        """Distinct particles of the group side that touched the other side in the interval."""
        key = (a, b) if a in self._world.models else (b, a)
        if key[1] not in self._world.particle_groups:
            return ()
        touched: set[int] = set()
        for step, particles in self._touched_particles.get(key, []):
            if interval.start <= step < interval.end:
                touched |= particles
        return ((vocab.PARTICLE_COUNT, len(touched)),)

    def _intervals(self, steps: list[int], last_step: int) -> list[Interval]:
        gap = round(self._th.merge_gap_s / self._world.dt)
        shortest = round(self._th.min_duration_s / self._world.dt)
        return debounce(runs(steps, self.period, last_step), gap, shortest)

    def _translations(
        self, group: str, holder: str, samples: list[tuple[int, np.ndarray]]
    ) -> list[ev.Event]:
        # A sample at step s saw the particles that left during the period before it.
        starts = [max(0, s - self.period) for s, _ in samples]
        gap = round(self._th.translation_merge_gap_s / self._world.dt)
        intervals = debounce(runs(starts, self.period, starts[-1] + self.period), gap, 0)
        roles = ((vocab.PARTICLE_TYPE, group), (vocab.OBJECT_ACTED_ON, holder))
        found = []
        for i in intervals:
            # Distinct particles: one can leave, be taken back (the pour assist moves it to
            # the opening, inside the bottle's box) and leave again within one event.
            left = [indices for s, indices in samples if i.start < s <= i.end]
            count = len(np.unique(np.concatenate(left))) if left else 0
            found.append(
                ev.Event(
                    i.start,
                    i.end,
                    vocab.PARTICLE_TRANSLATION,
                    roles,
                    ((vocab.PARTICLE_COUNT, count),),
                )
            )
        return found


def _in_contact(a: str, b: str) -> tuple[tuple[str, str], ...]:
    first, second = sorted((a, b))
    return ((vocab.IN_CONTACT, first), (vocab.IN_CONTACT, second))


def _owners(bodies: set[int], names: dict[int, str], particles_of: dict[str, set[int]]) -> set[str]:
    """The owners of some of a sample's touching bodies: `names` names the non-particles,
    `particles_of` holds each group's touching particle bodies."""
    found = {names[b] for b in bodies.intersection(names)}
    found.update(group for group, mine in particles_of.items() if not bodies.isdisjoint(mine))
    return found


def _outside(positions: np.ndarray, box: np.ndarray, margin: float) -> np.ndarray:
    """(N,) bool: the particles outside the box grown by the margin on every side."""
    low, high = box
    return np.any((positions < low - margin) | (positions > high + margin), axis=1)


Bounds = list[list[float]]  # [low, high]: a world-axis box as Python floats


def _within(inner: Bounds, outer: Bounds, margin: float) -> bool:
    """Whether no point of `inner` lies outside `outer` grown by the margin: the same float
    arithmetic as `_outside`, so that True means `_outside` finds none (NaN gives False)."""
    (a, b, c), (d, e, f) = inner
    (lo_a, lo_b, lo_c), (hi_a, hi_b, hi_c) = outer
    return (
        lo_a - margin <= a
        and lo_b - margin <= b
        and lo_c - margin <= c
        and d <= hi_a + margin
        and e <= hi_b + margin
        and f <= hi_c + margin
    )


def _apart(one: Bounds, other: Bounds) -> bool:
    """Whether the two closed boxes certainly share no point (NaN gives False)."""
    (a, b, c), (d, e, f) = one
    (lo_a, lo_b, lo_c), (hi_a, hi_b, hi_c) = other
    return d < lo_a or e < lo_b or f < lo_c or a > hi_a or b > hi_b or c > hi_c
