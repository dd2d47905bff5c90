"""The pancake demonstrator: pour batter onto the maker, let it set, flip it with the spatula.

The script is what a person would do, with skill parameters drawn per episode: grasp the
bottle from the side, carry its opening over the maker (missing the centre by `aim_error`),
tilt it by turning the wrist at `tilt_speed` while the opening drifts in the table plane at
`drift_speed` (a sloppy pour draws a long pancake or spills), put the bottle back; wait; grasp
the spatula, slide the blade in at `approach_pitch` towards the pancake, `approach_depth` past
what the demonstrator sees as its centre, lift it to `flip_height` over the maker (missing its
centre by `flip_offset`), turn the blade over at `flip_speed` and take the spatula away.
What happens to the batter is the physics' business.
"""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np

from vrdemo.demonstrators.base import Demonstrator, Task, draw_parameters
from vrdemo.demonstrators.motion import Mover, Pose, compose, euler, rotate, vec
from vrdemo.sim import World
from vrdemo.sim.spec import WORLDS

TASK = Task(
    name="pancake",
    world_file=WORLDS / "pancake.yaml",
    instructions=(
        "make a pancake",
        "pour the batter onto the pancake maker",
        "flip the pancake",
    ),
    parameter_ranges={
        "pour_height": (0.05, 0.16),
        "aim_error": (0.0, 0.05),
        "aim_direction": (-math.pi, math.pi),
        "drift_speed": (0.0, 0.1),
        "drift_direction": (-math.pi, math.pi),
        "tilt_speed": (1.1, 2.4),
        "tilt_max": (2.2, 2.7),
        "pour_hold": (1.0, 1.8),
        "set_wait": (0.2, 0.7),
        "approach_yaw": (-0.5, 0.5),
        "approach_pitch": (0.05, 0.25),
        "approach_depth": (0.0, 0.09),
        "flip_height": (0.1, 0.2),
        "flip_offset": (0.0, 0.05),
        "flip_offset_direction": (-math.pi, math.pi),
        "flip_speed": (5.5, 11.0),
    },
)

BLADE_TIP = (0.11, 0.0, 0.0)
#: How far the demonstrator holds the pancake off the maker's centre, against the throw.
FLIP_LEAD = 0.04
#: The longest the demonstrator waits for the batter to set before it flips anyway.
MAX_SET_WAIT = 3.0
#: Wrist turn (rad) reached before the pour proper starts: the batter is about to run out.
PRE_TILT = 1.3


class PancakeDemonstrator(Demonstrator):
    def __init__(self, world: World, seed: int, overrides: dict[str, float] | None = None) -> None:
        params = draw_parameters(TASK.parameter_ranges, seed, overrides)
        super().__init__(TASK, world, params, max_seconds=20.0)
        self.move = Mover(world)

    def script(self) -> Iterator[None]:
        self.phase = "pour the batter onto the pancake maker"
        yield from self._pour()
        # Like a cook, wait until the batter has visibly set (at most a few seconds), then some.
        for _ in range(self.move.steps(MAX_SET_WAIT)):
            if self.world.pancake is None or self.world.pancake.pancake_body is not None:
                break
            yield from self.move.wait(self.world.dt)
        yield from self.move.wait(self.params["set_wait"])
        self.phase = "flip the pancake"
        yield from self._flip()
        yield from self.move.wait(0.8)

    # -- pouring ---------------------------------------------------------------------------

    def _pour(self) -> Iterator[None]:
        world, move, p = self.world, self.move, self.params
        bottle_spec = world.spec.objects["batter_bottle"]
        start = move.tool_pose("batter_bottle")
        yield from move.grasp_from_side("batter_bottle")

        opening = np.asarray(bottle_spec.opening or (0, 0, 0))
        maker = np.asarray(world.model_pose("pancake_maker")[0])
        surface = maker[2] + 0.04
        aim = maker + p["aim_error"] * np.array(
            [math.cos(p["aim_direction"]), math.sin(p["aim_direction"]), 0.0]
        )
        pour_point = np.array([aim[0], aim[1], surface + p["pour_height"]])
        drift = p["drift_speed"] * np.array(
            [math.cos(p["drift_direction"]), math.sin(p["drift_direction"]), 0.0]
        )

        def bottle_pose(point: np.ndarray, tilt: float) -> Pose:
            # Turn the wrist: the bottle rolls about the world x axis around its opening.
            orn = euler(tilt, 0.0, 0.0)
            return vec(point - rotate(orn, opening)), orn

        lifted = bottle_pose(pour_point + np.array((0, 0, 0.2)), 0.0)
        carried_over = (vec(np.asarray(start[0]) + np.array((0, 0, 0.15))), start[1])
        yield from move.move_tool(carried_over, 0.6)
        yield from move.move_tool(lifted, 0.8)
        # Tip the bottle to just short of where batter runs out while lowering the opening.
        yield from move.move_tool(bottle_pose(pour_point, PRE_TILT), 0.6)

        tilt_steps = move.steps((p["tilt_max"] - PRE_TILT) / p["tilt_speed"])
        hold_steps = move.steps(p["pour_hold"])

        def pouring() -> Iterator[Pose]:
            for i in range(1, tilt_steps + hold_steps + 1):
                tilt = PRE_TILT + (p["tilt_max"] - PRE_TILT) * min(1.0, i / tilt_steps)
                yield bottle_pose(pour_point + drift * i * world.dt, tilt)

        yield from move.follow_tool(pouring())
        end_point = pour_point + drift * (tilt_steps + hold_steps) * world.dt
        yield from move.move_tool(bottle_pose(end_point + np.array((0, 0, 0.2)), 0.0), 0.7)
        yield from move.move_tool(carried_over, 0.8)
        yield from move.move_tool(
            (vec(np.asarray(start[0]) + np.array((0, 0, 0.005))), start[1]), 0.4
        )
        yield from move.open(0.2)
        back = move.palm()
        yield from move.move_palm(
            (vec(np.asarray(back[0]) - np.array((0.1, 0, -0.1))), back[1]), 0.4
        )

    # -- flipping --------------------------------------------------------------------------

    def _pancake_centre(self) -> np.ndarray:
        """Where the demonstrator sees the batter on the maker (the mean of what lies there)."""
        positions = self.world.particle_positions("batter")
        on_maker = self.world.on_top_of("pancake_maker", positions, 0.05)
        if not on_maker.any():
            return np.asarray(self.world.model_pose("pancake_maker")[0]) + np.array((0, 0, 0.045))
        return positions[on_maker].mean(axis=0)

    def _lifted_batter_centre(self, surface: float, fallback: np.ndarray) -> np.ndarray:
        """Where the demonstrator sees the batter it has lifted off the maker."""
        positions = self.world.particle_positions("batter")
        lifted = positions[:, 2] > surface + 0.015
        if not lifted.any():
            return fallback
        return positions[lifted].mean(axis=0)

    def _flip(self) -> Iterator[None]:
        world, move, p = self.world, self.move, self.params
        yield from move.grasp_from_above("spatula")

        centre = self._pancake_centre()
        surface = np.asarray(world.model_pose("pancake_maker")[0])[2] + 0.04
        approach_yaw = -math.pi / 2 + p["approach_yaw"]  # from the +y side towards -y
        heading = np.array([math.cos(approach_yaw), math.sin(approach_yaw), 0.0])
        pitched = euler(0.0, p["approach_pitch"], approach_yaw)

        def blade_at(tip: np.ndarray, orn: tuple[float, float, float, float]) -> Pose:
            return vec(tip - rotate(orn, BLADE_TIP)), orn

        start_tip = centre - heading * 0.09
        start_tip[2] = surface + 0.002
        end_tip = centre + heading * p["approach_depth"]
        end_tip[2] = surface + 0.001
        yield from move.move_tool(blade_at(start_tip + np.array((0, 0, 0.08)), pitched), 0.8)
        yield from move.move_tool(blade_at(start_tip, pitched), 0.6)
        yield from move.move_tool(blade_at(end_tip, pitched), 0.8)

        level = euler(0.0, 0.0, approach_yaw)
        yield from move.move_tool(blade_at(end_tip + np.array((0, 0, 0.03)), level), 0.4)
        # Bring the blade's middle over the maker (missing its centre by flip_offset).
        maker = np.asarray(world.model_pose("pancake_maker")[0])
        miss = p["flip_offset"] * np.array(
            [math.cos(p["flip_offset_direction"]), math.sin(p["flip_offset_direction"]), 0.0]
        )
        # Turning the blade over throws the pancake towards the blade's -y side: lead it.
        lead = rotate(level, (0.0, FLIP_LEAD, 0.0))
        shift = maker + miss + lead - self._lifted_batter_centre(surface, end_tip)
        over = end_tip + shift
        over[2] = surface + p["flip_height"]
        yield from move.move_tool(blade_at(over, level), 0.7)
        yield from move.wait(0.2)

        # Turn the blade over about its own long axis (through the blade's middle).
        lifted = move.commanded_tool()
        blade_centre = (vec(np.asarray(BLADE_TIP) / 2), (0.0, 0.0, 0.0, 1.0))
        centre_pose = compose(lifted, blade_centre)
        turn_steps = move.steps(math.pi / p["flip_speed"])

        def turning() -> Iterator[Pose]:
            for i in range(1, turn_steps + 1):
                angle = math.pi * i / turn_steps
                turned = compose(centre_pose, ((0.0, 0.0, 0.0), euler(angle, 0.0, 0.0)))
                yield compose(turned, ((-BLADE_TIP[0] / 2, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)))

        yield from move.follow_tool(turning())
        yield from move.wait(0.3)
        away = move.commanded_tool()
        yield from move.move_tool(
            (vec(np.asarray(away[0]) + heading * -0.2 + np.array((0, 0, 0.1))), away[1]), 0.8
        )
