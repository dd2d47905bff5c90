"""The simulated hand: a palm with two finger links, driven to a target pose each step.

The palm is held by a fixed constraint to the commanded pose with a bounded force (like the
paper's tracked hand: it follows the target but is stopped by what it pushes against). The
fingers are links on prismatic joints along the hand's y axis, pointing along the hand's -z
axis; `grip` 0 opens them fully, 1 closes them until they meet (or meet an object: their
motors have a bounded force). Holding is the grasp assist's business (vrdemo.sim.assists).
"""

from __future__ import annotations

from collections.abc import Sequence

from vrdemo.sim.bullet import pb
from vrdemo.sim.scene import Model, Pose
from vrdemo.sim.spec import HandSpec


class Hand:
    """The gripper. `target` is the last commanded (position, orientation_xyzw, grip)."""

    model = "hand"

    def __init__(self, client: int, spec: HandSpec, start: Pose) -> None:
        self._client = client
        self._spec = spec
        self.body_id = self._build(start)
        self.finger_links: tuple[int, int] = (0, 1)
        self.holding: str | None = None
        self._target: tuple[tuple[float, float, float], tuple[float, float, float, float], float]
        self._target = (start[0], start[1], 0.0)
        self._drive = pb.createConstraint(
            self.body_id,
            -1,
            -1,
            -1,
            pb.JOINT_FIXED,
            (0.0, 0.0, 0.0),
            (0.0, 0.0, 0.0),
            start[0],
            childFrameOrientation=start[1],
            physicsClientId=client,
        )
        self._dirty = True
        self._clamped: list[float] | None = None

    def _build(self, start: Pose) -> int:
        spec, client = self._spec, self._client
        palm_half = [s / 2 for s in spec.palm_size]
        finger_half = [s / 2 for s in spec.finger_size]
        palm = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=palm_half, physicsClientId=client)
        finger = pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=finger_half, physicsClientId=client
        )
        palm_visual = pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=palm_half, rgbaColor=(0.9, 0.7, 0.6, 1), physicsClientId=client
        )
        finger_visual = pb.createVisualShape(
            pb.GEOM_BOX,
            halfExtents=finger_half,
            rgbaColor=(0.8, 0.6, 0.5, 1),
            physicsClientId=client,
        )
        finger_z = -(palm_half[2] + finger_half[2])
        body = pb.createMultiBody(
            baseMass=spec.palm_mass,
            baseCollisionShapeIndex=palm,
            baseVisualShapeIndex=palm_visual,
            basePosition=start[0],
            baseOrientation=start[1],
            linkMasses=[spec.finger_mass, spec.finger_mass],
            linkCollisionShapeIndices=[finger, finger],
            linkVisualShapeIndices=[finger_visual, finger_visual],
            linkPositions=[(0.0, 0.0, finger_z), (0.0, 0.0, finger_z)],
            linkOrientations=[(0.0, 0.0, 0.0, 1.0)] * 2,
            linkInertialFramePositions=[(0.0, 0.0, 0.0)] * 2,
            linkInertialFrameOrientations=[(0.0, 0.0, 0.0, 1.0)] * 2,
            linkParentIndices=[0, 0],
            linkJointTypes=[pb.JOINT_PRISMATIC, pb.JOINT_PRISMATIC],
            linkJointAxis=[(0.0, 1.0, 0.0), (0.0, -1.0, 0.0)],
            physicsClientId=client,
        )
        for link in (-1, 0, 1):
            pb.changeDynamics(body, link, lateralFriction=spec.friction, physicsClientId=client)
        for joint in (0, 1):
            pb.resetJointState(body, joint, self._finger_position(0.0), physicsClientId=client)
        return body

    def _finger_position(self, grip: float) -> float:
        """Joint position of each finger (its centre's distance from the palm's mid-plane)."""
        closed = self._spec.finger_size[1] / 2
        return self._spec.finger_open - grip * (self._spec.finger_open - closed)

    def model_entry(self) -> Model:
        links = {"base": -1, "finger_left": 0, "finger_right": 1}
        return Model(name="hand", body_id=self.body_id, cls=self._spec.cls, links=links)

    @property
    def target(
        self,
    ) -> tuple[tuple[float, float, float], tuple[float, float, float, float], float]:
        return self._target

    @property
    def grip(self) -> float:
        return self._target[2]

    def set_target(
        self, position: Sequence[float], orientation_xyzw: Sequence[float], grip: float
    ) -> None:
        """Command the palm pose and the grip (0 open .. 1 closed) for the coming steps."""
        pos = (float(position[0]), float(position[1]), float(position[2]))
        q = orientation_xyzw
        orn = (float(q[0]), float(q[1]), float(q[2]), float(q[3]))
        grip = min(1.0, max(0.0, float(grip)))
        if (pos, orn, grip) != self._target:
            self._target = (pos, orn, grip)
            self._dirty = True

    def apply(self) -> None:
        """Send the target to the drive constraint and finger motors (only when it changed)."""
        if not self._dirty:
            return
        pos, orn, grip = self._target
        pb.changeConstraint(
            self._drive,
            jointChildPivot=pos,
            jointChildFrameOrientation=orn,
            maxForce=self._spec.drive_force,
            physicsClientId=self._client,
        )
        fingers = self._clamped or [self._finger_position(grip)] * 2
        pb.setJointMotorControlArray(
            self.body_id,
            [0, 1],
            pb.POSITION_CONTROL,
            targetPositions=fingers,
            forces=[self._spec.finger_force] * 2,
            positionGains=[0.2, 0.2],
            physicsClientId=self._client,
        )
        self._dirty = False

    def clamp_fingers(self, clamped: bool) -> None:
        """Hold the fingers where they are (while an object is held: squeezing a rigidly
        attached object would only push the fingers through it), or follow the grip again."""
        if clamped:
            states = pb.getJointStates(self.body_id, [0, 1], physicsClientId=self._client)
            self._clamped = [s[0] for s in states]
        else:
            self._clamped = None
        self._dirty = True

    def pose(self) -> Pose:
        position, orientation = pb.getBasePositionAndOrientation(
            self.body_id, physicsClientId=self._client
        )
        return tuple(position), tuple(orientation)
