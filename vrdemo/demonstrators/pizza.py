"""The pizza demonstrator: pour sauce on the dough, spread it, scatter cheese and champignons.

The script is what a person would do, with skill parameters drawn per episode: grasp the cup
from the side, tip it over the dough (the circle it pours along is off the dough's centre by
`aim_error`, of radius `pour_radius`, `pour_height` above the dough), put it back; grasp the
spoon, push the sauce outwards in `spread_passes` strokes that reach `spread_reach` times the
dough's radius (beyond 1 they push sauce off the dough); for each topping, pull the spoon head
through the bowl `scoop_depth` above its bottom, carry it over the pizza (missing its centre
by `scatter_error`) and tip it by `scatter_tilt` to let the pieces drop. What lands where is
the physics' business.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from vrdemo.demonstrators.base import Demonstrator, Task, draw_parameters
from vrdemo.demonstrators.motion import Mover, Pose, Quat, compose, euler, rotate, vec
from vrdemo.sim import World
from vrdemo.sim.spec import WORLDS

TASK = Task(
    name="pizza",
    world_file=WORLDS / "pizza.yaml",
    instructions=(
        "make a pizza",
        "pour the sauce onto the dough",
        "spread the sauce",
        "add cheese topping to the pizza",
        "add champignon topping to the pizza",
    ),
    parameter_ranges={
        "pour_height": (0.06, 0.14),
        "aim_error": (0.0, 0.09),
        "aim_direction": (-math.pi, math.pi),
        "pour_radius": (0.0, 0.08),
        "tilt_speed": (1.0, 2.2),
        "tilt_max": (2.0, 2.6),
        "pour_time": (1.5, 2.5),
        "spread_passes": (1.0, 4.0),
        "spread_reach": (0.5, 1.3),
        "spread_direction": (-math.pi, math.pi),
        "scoop_depth": (0.0, 0.012),
        "scatter_error": (0.0, 0.14),
        "scatter_direction": (-math.pi, math.pi),
        "scatter_tilt": (0.7, 1.4),
    },
)

#: Wrist turn (rad) reached before the pour proper starts: the sauce is about to run out.
PRE_TILT = 1.0
HEAD_CENTRE = (0.035, 0.0, 0.0)
CRUST_INNER_RADIUS = 0.129
TOPPING_BOWLS = ("cheese_bowl", "champignon_bowl")


class PizzaDemonstrator(Demonstrator):
    def __init__(self, world: World, seed: int, overrides: dict[str, float] | None = None) -> None:
        params = draw_parameters(TASK.parameter_ranges, seed, overrides)
        super().__init__(TASK, world, params, max_seconds=34.0)
        self.move = Mover(world)
        dough_pos = np.asarray(world.model_pose("pizza_dough")[0])
        self.dough_top = dough_pos + np.array((0.0, 0.0, 0.012))

    def script(self) -> Iterator[None]:
        self.phase = self.task.instructions[1]
        yield from self._pour()
        yield from self.move.grasp_from_above("spoon")
        self.phase = self.task.instructions[2]
        yield from self._spread()
        for bowl, instruction in zip(TOPPING_BOWLS, self.task.instructions[3:], strict=True):
            self.phase = instruction
            yield from self._scoop(bowl)
            yield from self._scatter()
        yield from self.move.wait(0.6)

    # -- sauce -----------------------------------------------------------------------------

    def _pour(self) -> Iterator[None]:
        world, move, p = self.world, self.move, self.params
        opening = np.asarray(world.spec.objects["sauce_cup"].opening or (0, 0, 0))
        start = move.tool_pose("sauce_cup")
        yield from move.grasp_from_side("sauce_cup")
        centre = self.dough_top + p["aim_error"] * np.array(
            [math.cos(p["aim_direction"]), math.sin(p["aim_direction"]), 0.0]
        )
        centre[2] += p["pour_height"]

        def cup_pose(point: np.ndarray, tilt: float) -> Pose:
            orn = euler(tilt, 0.0, 0.0)
            return vec(point - rotate(orn, opening)), orn

        def circle(t: float) -> np.ndarray:
            angle = 2 * math.pi * t / p["pour_time"]
            radius = p["pour_radius"]
            return centre + radius * np.array((math.cos(angle), math.sin(angle), 0.0))

        carried = (vec(np.asarray(start[0]) + np.array((0.0, 0.0, 0.15))), start[1])
        yield from move.move_tool(carried, 0.6)
        yield from move.move_tool(cup_pose(circle(0.0) + np.array((0, 0, 0.15)), 0.0), 0.8)
        yield from move.move_tool(cup_pose(circle(0.0), PRE_TILT), 0.6)
        tilt_steps = move.steps((p["tilt_max"] - PRE_TILT) / p["tilt_speed"])
        pour_steps = max(tilt_steps, move.steps(p["pour_time"]))

        def pouring() -> Iterator[Pose]:
            for i in range(1, pour_steps + 1):
                tilt = PRE_TILT + (p["tilt_max"] - PRE_TILT) * min(1.0, i / tilt_steps)
                yield cup_pose(circle(i * world.dt), tilt)

        yield from move.follow_tool(pouring())
        end = circle(pour_steps * world.dt)
        yield from move.move_tool(cup_pose(end + np.array((0, 0, 0.15)), 0.0), 0.7)
        yield from move.move_tool(carried, 0.7)
        yield from move.move_tool(
            (vec(np.asarray(start[0]) + np.array((0, 0, 0.005))), start[1]), 0.4
        )
        yield from move.open(0.2)
        back = move.palm()
        yield from move.move_palm(
            (vec(np.asarray(back[0]) + np.array((-0.1, 0, 0.1))), back[1]), 0.4
        )

    def _head_at(self, point: np.ndarray, orn: Quat) -> Pose:
        """The spoon pose that puts the head's centre (bottom face) at `point`."""
        return vec(point - rotate(orn, HEAD_CENTRE)), orn

    def _spread(self) -> Iterator[None]:
        move, p = self.move, self.params
        radius = self._dough_radius()
        passes = max(1, round(p["spread_passes"]))
        for k in range(passes):
            angle = p["spread_direction"] + 2 * math.pi * k / passes
            heading = np.array((math.cos(angle), math.sin(angle), 0.0))
            flat = euler(0.0, 0.0, angle)
            start = self.dough_top - heading * 0.02 + np.array((0, 0, 0.001))
            end = self.dough_top + heading * radius * p["spread_reach"] + np.array((0, 0, 0.001))
            yield from move.move_tool(self._head_at(start + np.array((0, 0, 0.04)), flat), 0.4)
            yield from move.move_tool(self._head_at(start, flat), 0.25)
            yield from move.move_tool(self._head_at(end, flat), 0.6)
            yield from move.move_tool(self._head_at(end + np.array((0, 0, 0.04)), flat), 0.2)
        # Tip off the sauce left on the head over the dough before going to the bowls.
        yield from self._tip_over(self.dough_top + np.array((0, 0, 0.05)), 1.3)

    def _dough_radius(self) -> float:
        """Radius of the dough inside its crust (what a cook spreads the sauce over)."""
        return CRUST_INNER_RADIUS

    # -- toppings --------------------------------------------------------------------------

    def _scoop(self, bowl: str) -> Iterator[None]:
        move, p = self.move, self.params
        centre = np.asarray(self.world.model_pose(bowl)[0])
        floor = centre[2] + 0.006 + p["scoop_depth"]
        towards = self.dough_top - centre
        angle = math.atan2(towards[1], towards[0]) + math.pi  # scoop away from the pizza
        heading = np.array((math.cos(angle), math.sin(angle), 0.0))
        tipped = euler(0.0, 0.12, angle)
        level = euler(0.0, 0.0, angle)
        start = centre - heading * 0.05
        start[2] = floor
        end = centre + heading * 0.035
        end[2] = floor
        yield from move.move_tool(self._head_at(start + np.array((0, 0, 0.08)), tipped), 0.8)
        yield from move.move_tool(self._head_at(start, tipped), 0.3)
        yield from move.move_tool(self._head_at(end, tipped), 0.6)
        yield from move.move_tool(self._head_at(end + np.array((0, 0, 0.01)), level), 0.2)
        yield from move.move_tool(self._head_at(end + np.array((0, 0, 0.12)), level), 0.5)

    def _scatter(self) -> Iterator[None]:
        p = self.params
        spot = self.dough_top + p["scatter_error"] * np.array(
            [math.cos(p["scatter_direction"]), math.sin(p["scatter_direction"]), 0.0]
        )
        spot[2] += 0.1
        yield from self._tip_over(spot, p["scatter_tilt"])

    def _tip_over(self, spot: np.ndarray, tilt: float) -> Iterator[None]:
        """Carry the head over `spot` level, tip it sideways by `tilt` (about its long axis)
        to let what lies on it drop, and level it again."""
        move = self.move
        held = move.commanded_tool()
        yaw_axis = rotate(held[1], (1.0, 0.0, 0.0))
        level = euler(0.0, 0.0, math.atan2(yaw_axis[1], yaw_axis[0]))
        yield from move.move_tool(self._head_at(spot, level), 0.7)
        head = compose(self._head_at(spot, level), (HEAD_CENTRE, (0.0, 0.0, 0.0, 1.0)))
        tipped = compose(head, ((0.0, 0.0, 0.0), euler(tilt, 0.0, 0.0)))
        back = (vec(-np.asarray(HEAD_CENTRE)), (0.0, 0.0, 0.0, 1.0))
        yield from move.move_tool(compose(tipped, back), 0.35)
        yield from move.wait(0.25)
        yield from move.move_tool(self._head_at(spot, level), 0.3)
