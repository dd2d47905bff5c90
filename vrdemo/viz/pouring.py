"""What Fig. 5 and Fig. 6 share: for each selected pancake episode, the pancake's roundness
(the computed predicate ``pancake_roundness`` of the pancake that rules/pancake.dl names with
``pancake_model/1``: the batter lying on the maker), the instant it was measured at, the pour
interval, and the path of the bottle's opening over it.

Each is bound by the user's goal when it binds ``T``, ``Roundness``, ``Start`` or ``End``, and
otherwise by the goals below (rules/pancake.dl), asked for all episodes at once.

By default the pour is the time the bottle is tilted around the batter's leaving it: the
paper's Fig. 6 shows the bottle top while tilting, and the ParticleTranslation events that
``pour_batter/4`` finds can be far shorter than the tilt (the recorder sees a particle leave
once it is outside the bottle's box). The tilted stretch is read from the raw data: the
samples of the bottle's grasp, nearest the pour event, while the bottle is held within
HOLD_DEG of its largest tilt (and past MIN_TILT_DEG). A goal that binds ``Start`` and ``End``
is taken as it is.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from vrdemo.kb import KnowledgeBase
from vrdemo.sim.spec import WorldSpec
from vrdemo.viz.bodies import BodyPoint, Path3, opening, paths
from vrdemo.viz.errors import WorldMismatch
from vrdemo.viz.figures import roundness_class
from vrdemo.viz.selection import Selected, Selection, complete

#: The pancake: the batter lying on the pancake maker (pancake_model/1 of rules/pancake.dl).
ROUNDNESS = "pancake_model(Pancake), pancake_roundness(Ep, Pancake, T, Roundness)"
PARTICLES = "pancake_model(Pancake), particles_at(Ep, Pancake, T, Points)"
#: The pancake is measured when the spatula is taken up (as pancake_quality/2 does), or at the
#: end of an episode in which the spatula never is.
SHAPE_INSTANT = "( grasp_spatula(Ep, _, T0, _) -> T = T0 ; episode_end(Ep, T) )"
#: The pour: from the first batter leaving the bottle to the last.
POUR_INTERVAL = (
    "aggregate_all(min(S), pour_batter(Ep, _, S, _), Start),"
    " aggregate_all(max(E), pour_batter(Ep, _, _, E), End)"
)
#: The grasp of the bottle that holds the pour (else the pour itself).
HELD = (
    "( grasp_mondamin(Ep, _, GraspStart, GraspEnd), GraspStart =< Start, End =< GraspEnd"
    " -> true ; GraspStart = Start, GraspEnd = End )"
)
HOLD_DEG = 15.0  # how far below its largest tilt the bottle still counts as held tilted
MIN_TILT_DEG = 45.0  # a bottle tilted less than this is not pouring


@dataclass(frozen=True)
class PourCase:
    """One episode's pancake and pour."""

    selected: Selected
    roundness: float
    shape_time: float
    start: float
    end: float
    opening: Path3

    @property
    def roundness_class(self) -> int:
        return roundness_class(self.roundness)

    def drift_m(self) -> float:
        """How far the opening moved from its starting point in the table plane (the paper's
        "drift away up to 10-15 cm from their starting points"): the largest distance."""
        if len(self.opening) == 0:
            return 0.0
        xy = self.opening.points[:, :2]
        return float(np.linalg.norm(xy - xy[0], axis=1).max())


def batter(spec: WorldSpec) -> tuple[str, BodyPoint]:
    """The pancake's particle group and the opening of the bottle it starts in."""
    if spec.assists.pancake is None:
        raise WorldMismatch(f"world {spec.name}: no pancake assist names the batter")
    group = spec.assists.pancake.group
    container = spec.particles[group].container
    if container is None:
        raise WorldMismatch(f"world {spec.name}: particles.{group} has no container")
    return group, opening(spec, container)


def batter_group(worlds: Iterable[WorldSpec]) -> str:
    """The batter's particle group, which the episodes' worlds must agree on (a figure of many
    episodes asks its rules about one group)."""
    groups = sorted({batter(spec)[0] for spec in worlds})
    if len(groups) != 1:
        raise WorldMismatch(f"the episodes' worlds name the batter differently: {groups}")
    return groups[0]


def pour_cases(
    kb: KnowledgeBase, selection: Selection, worlds: Mapping[str, WorldSpec]
) -> tuple[list[PourCase], Selection]:
    """The pour of each selected episode, the bottle's opening taken from the episode's own
    world (``worlds`` by IRI)."""
    group = batter_group(worlds[s.episode.iri] for s in selection.chosen)
    asked = {s.episode.iri for s in selection.chosen if given(s, ("Start", "End"))}
    selection = complete(kb, selection, ("T",), SHAPE_INSTANT, "no instant to measure")
    selection = complete(kb, selection, ("Roundness",), ROUNDNESS, f"too few {group} particles")
    selection = complete(kb, selection, ("Start", "End"), POUR_INTERVAL, "no pour of batter")
    selection = complete(kb, selection, ("GraspStart", "GraspEnd"), HELD, "no grasp")
    chosen = selection.chosen
    windows = [
        ("Start", "End") if s.episode.iri in asked else ("GraspStart", "GraspEnd") for s in chosen
    ]
    reads = paths(
        kb,
        [
            (s.episode, batter(worlds[s.episode.iri])[1], s.number(a), s.number(b))
            for s, (a, b) in zip(chosen, windows, strict=True)
        ],
    )
    cases = []
    for s, path in zip(chosen, reads, strict=True):
        start, end = s.number("Start"), s.number("End")
        if s.episode.iri not in asked:
            path = tilted_stretch(path, start, end)
            start, end = (float(path.t[0]), float(path.t[-1])) if len(path) else (start, end)
        cases.append(PourCase(s, s.number("Roundness"), s.number("T"), start, end, path))
    return cases, selection


def given(selected: Selected, names: tuple[str, ...]) -> bool:
    return all(selected.values.get(n) is not None for n in names)


def tilted_stretch(path: Path3, start: float, end: float) -> Path3:
    """The samples around [start, end] while the bottle is held tilted: its axis within
    HOLD_DEG of the largest tilt of the grasp. The run of such samples that meets
    [start, end] (or comes nearest to it), else [start, end] itself."""
    if not len(path):
        return path
    tilt = np.degrees(np.arccos(np.clip(path.axes[:, 2], -1.0, 1.0)))
    inside = (path.t >= start) & (path.t <= end)
    if not inside.any():
        inside[np.argmin(np.abs(path.t - (start + end) / 2))] = True
    held = (tilt >= tilt.max() - HOLD_DEG) & (tilt >= MIN_TILT_DEG)
    runs = np.split(np.arange(len(path)), np.flatnonzero(np.diff(held.astype(int))) + 1)
    candidates = [r for r in runs if held[r[0]]]
    if not candidates:
        keep = np.flatnonzero(inside)
    else:
        centre = float(np.mean(path.t[inside]))
        keep = min(candidates, key=lambda r: float(np.min(np.abs(path.t[r] - centre))))
    return Path3(path.t[keep], path.points[keep], path.axes[keep])
