"""What Fig. 5 and Fig. 6 share: for each selected pancake episode, the pancake's roundness
(the computed predicate ``pancake_roundness``), the instant it was measured at, the pour
interval, and the path of the bottle's opening over it.

Each is bound by the user's goal when it binds ``T``, ``Roundness``, ``Start`` or ``End``, and
otherwise by the goals below (rules/pancake.dl), asked for all episodes at once.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vrdemo.kb import KnowledgeBase
from vrdemo.sim.spec import WorldSpec
from vrdemo.viz.bodies import BodyPoint, Path3, opening, paths
from vrdemo.viz.errors import WorldMismatch
from vrdemo.viz.figures import roundness_class
from vrdemo.viz.selection import Selected, Selection, complete, curie

#: The pancake is measured when the spatula is taken up (as pancake_quality/2 does), or at the
#: end of an episode in which the spatula never is.
SHAPE_INSTANT = "( grasp_spatula(Ep, _, T0, _) -> T = T0 ; episode_end(Ep, T) )"
#: The pour: from the first batter leaving the bottle to the last.
POUR_INTERVAL = (
    "aggregate_all(min(S), pour_batter(Ep, _, S, _), Start),"
    " aggregate_all(max(E), pour_batter(Ep, _, _, E), End)"
)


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


def pour_cases(
    kb: KnowledgeBase, selection: Selection, spec: WorldSpec
) -> tuple[list[PourCase], Selection]:
    group, bottle_opening = batter(spec)
    group_class = spec.particles[group].cls
    roundness = f"pancake_roundness(Ep, {curie(group_class)}, T, Roundness)"
    selection = complete(kb, selection, ("T",), SHAPE_INSTANT, "no instant to measure")
    selection = complete(kb, selection, ("Roundness",), roundness, f"too few {group} particles")
    selection = complete(kb, selection, ("Start", "End"), POUR_INTERVAL, "no pour of batter")
    chosen = selection.chosen
    openings = paths(
        kb, [(s.episode, bottle_opening, s.number("Start"), s.number("End")) for s in chosen]
    )
    cases = [
        PourCase(s, s.number("Roundness"), s.number("T"), s.number("Start"), s.number("End"), o)
        for s, o in zip(chosen, openings, strict=True)
    ]
    return cases, selection
