"""Hand motions for scripted demonstrators: generators that set the hand target once per step.

A skill is a generator that yields once per physics step after commanding the hand; the
demonstrator's `act()` advances it. Tools are steered through the hand: the pose of a held
tool relative to the palm is measured once after the grasp (it is whatever the physics left)
and every commanded tool pose is turned into a palm pose with it.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence

import numpy as np

from vrdemo.sim import World, portable
from vrdemo.sim.bullet import pb

Vec = tuple[float, float, float]
Quat = tuple[float, float, float, float]
Pose = tuple[Vec, Quat]
Motion = Iterator[None]

#: Side grasp: the palm this far from the grasp point, fingers along world +x.
SIDE_PALM_OFFSET = 0.055
#: Top grasp: the palm this far above the grasp point (fingertips just clear the table).
TOP_PALM_HEIGHT = 0.088


def vec(values: Sequence[float] | np.ndarray) -> Vec:
    return (float(values[0]), float(values[1]), float(values[2]))


def quat(values: Sequence[float]) -> Quat:
    return (float(values[0]), float(values[1]), float(values[2]), float(values[3]))


def euler(roll: float, pitch: float, yaw: float) -> Quat:
    return quat(pb.getQuaternionFromEuler((roll, pitch, yaw)))


def compose(a: Pose, b: Pose) -> Pose:
    pos, orn = pb.multiplyTransforms(a[0], a[1], b[0], b[1])
    return vec(pos), quat(orn)


def invert(a: Pose) -> Pose:
    pos, orn = pb.invertTransform(a[0], a[1])
    return vec(pos), quat(orn)


def rotate(q: Sequence[float], v: Sequence[float] | np.ndarray) -> np.ndarray:
    return portable.matrix_vector(np.array(pb.getMatrixFromQuaternion(q)).reshape(3, 3), v)


def slerp(a: Quat, b: Quat, s: float) -> Quat:
    qa, qb = np.asarray(a), np.asarray(b)
    dot = portable.dot(qa, qb)
    if dot < 0:
        qb, dot = -qb, -dot
    if dot > 0.9995:
        q = qa + s * (qb - qa)
    else:
        theta = math.acos(dot)
        q = (math.sin((1 - s) * theta) * qa + math.sin(s * theta) * qb) / math.sin(theta)
    return quat(q / portable.norm(q))


def smooth(s: float) -> float:
    """Minimum-jerk-like easing of a 0..1 progress value."""
    return s * s * (3 - 2 * s)


class Mover:
    """Commands the hand of a world: palm moves, grip changes, and held-tool moves."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.grip = 0.0
        self._tool_in_palm: Pose | None = None

    def steps(self, seconds: float) -> int:
        return max(1, round(seconds / self.world.dt))

    def palm(self) -> Pose:
        pos, orn, _ = self.world.hand.target
        return vec(pos), quat(orn)

    def move_palm(self, goal: Pose, seconds: float, grip: float | None = None) -> Motion:
        """Move the commanded palm pose (and grip) to `goal` in `seconds`, eased."""
        start = self.palm()
        grip_start, grip_goal = self.grip, self.grip if grip is None else grip
        n = self.steps(seconds)
        for i in range(1, n + 1):
            s = smooth(i / n)
            pos = np.asarray(start[0]) + s * (np.asarray(goal[0]) - np.asarray(start[0]))
            self.grip = grip_start + s * (grip_goal - grip_start)
            self.world.hand.set_target(pos, slerp(start[1], goal[1], s), self.grip)
            yield

    def wait(self, seconds: float) -> Motion:
        for _ in range(self.steps(seconds)):
            pos, orn = self.palm()
            self.world.hand.set_target(pos, orn, self.grip)
            yield

    def close(self, seconds: float = 0.3) -> Motion:
        yield from self.move_palm(self.palm(), seconds, grip=1.0)

    def open(self, seconds: float = 0.3) -> Motion:
        yield from self.move_palm(self.palm(), seconds, grip=0.0)
        self._tool_in_palm = None

    def _grasp_point(self, tool: str) -> np.ndarray:
        pos, orn = self.tool_pose(tool)
        return np.asarray(pos) + rotate(orn, self.world.spec.objects[tool].grasp or (0, 0, 0))

    def grasp_from_side(self, tool: str) -> Motion:
        """Approach from -x with the fingers horizontal, close on the tool, measure it."""
        side = euler(0.0, -math.pi / 2, 0.0)  # fingers along world +x, closing along y
        palm_at = self._grasp_point(tool) - np.array((SIDE_PALM_OFFSET, 0.0, 0.0))
        yield from self.move_palm((vec(palm_at + np.array((-0.1, 0.0, 0.12))), side), 0.7)
        yield from self.move_palm((vec(palm_at - np.array((0.1, 0.0, 0.0))), side), 0.35)
        yield from self.move_palm((vec(palm_at), side), 0.35)
        yield from self.close(0.3)
        yield from self.wait(0.1)
        self.measure_tool(tool)

    def grasp_from_above(self, tool: str) -> Motion:
        """Come down on the tool's grasp point with the fingers across its x axis."""
        _, orn = self.tool_pose(tool)
        x_axis = rotate(orn, (1.0, 0.0, 0.0))
        down = euler(0.0, 0.0, math.atan2(x_axis[1], x_axis[0]))
        palm_at = self._grasp_point(tool) + np.array((0.0, 0.0, TOP_PALM_HEIGHT))
        yield from self.move_palm((vec(palm_at + np.array((0.0, 0.0, 0.1))), down), 0.7)
        yield from self.move_palm((vec(palm_at), down), 0.35)
        yield from self.close(0.3)
        yield from self.wait(0.1)
        self.measure_tool(tool)

    def measure_tool(self, tool: str) -> None:
        """Remember where the held tool sits in the palm frame (after the grasp)."""
        palm = self.world.hand.pose()
        self._tool_in_palm = compose(invert((vec(palm[0]), quat(palm[1]))), self.tool_pose(tool))

    def tool_pose(self, tool: str) -> Pose:
        pos, orn = self.world.model_pose(tool)
        return vec(pos), quat(orn)

    def palm_for_tool(self, tool_goal: Pose) -> Pose:
        if self._tool_in_palm is None:
            raise RuntimeError("no tool measured in the hand")
        return compose(tool_goal, invert(self._tool_in_palm))

    def commanded_tool(self) -> Pose:
        if self._tool_in_palm is None:
            raise RuntimeError("no tool measured in the hand")
        return compose(self.palm(), self._tool_in_palm)

    def move_tool(self, goal: Pose, seconds: float) -> Motion:
        """Move the held tool (through the palm) to `goal` in `seconds`, eased."""
        yield from self.move_palm(self.palm_for_tool(goal), seconds)

    def follow_tool(self, poses: Iterator[Pose]) -> Motion:
        """Command one tool pose per step."""
        for pose in poses:
            pos, orn = self.palm_for_tool(pose)
            self.world.hand.set_target(pos, orn, self.grip)
            yield
