"""Scene building: PyBullet bodies for the table, the floor and the objects of a world file.

Every object is one rigid body (maximal coordinates: contacts with hundreds of particles cost
several times less than with a Featherstone multibody); a compound shape is a Bullet compound
of its parts, so an object has the single link "base". Which part a contact touched (the
spatula's blade, the spoon's head) follows from the part's geometry (`part_pose`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from vrdemo.sim.bullet import pb
from vrdemo.sim.spec import Box, Cylinder, ObjectSpec, Sphere, TableSpec, shape_parts

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]


@dataclass
class Model:
    """A body of the world: `links` maps link names to PyBullet link indices (base is -1)."""

    name: str
    body_id: int
    cls: str
    links: dict[str, int] = field(default_factory=dict)
    fixed: bool = False


def _shape_kwargs(part: Box | Cylinder | Sphere) -> dict[str, object]:
    if isinstance(part, Box):
        return {"shapeType": pb.GEOM_BOX, "halfExtents": [s / 2 for s in part.size]}
    if isinstance(part, Cylinder):
        return {"shapeType": pb.GEOM_CYLINDER, "radius": part.radius, "length": part.length}
    return {"shapeType": pb.GEOM_SPHERE, "radius": part.radius}


def _shape_arrays(parts: list[Box | Cylinder | Sphere]) -> dict[str, list[object]]:
    """The per-part argument lists of createCollisionShapeArray / createVisualShapeArray."""
    kinds = [_shape_kwargs(p) for p in parts]
    return {
        "shapeTypes": [k["shapeType"] for k in kinds],
        "halfExtents": [k.get("halfExtents", [0.0, 0.0, 0.0]) for k in kinds],
        "radii": [k.get("radius", 0.0) for k in kinds],
        "lengths": [k.get("length", 0.0) for k in kinds],
    }


def build_object(client: int, name: str, spec: ObjectSpec, pose: Pose) -> Model:
    """Create the object's rigid body at `pose` (its frame origin, not its centre of mass)."""
    parts = list(shape_parts(spec.shape).values())
    arrays = _shape_arrays(parts)
    positions = [list(p.offset) for p in parts]
    orientations = [list(pb.getQuaternionFromEuler(p.rpy)) for p in parts]
    collision = pb.createCollisionShapeArray(
        arrays["shapeTypes"],
        halfExtents=arrays["halfExtents"],
        radii=arrays["radii"],
        lengths=arrays["lengths"],
        collisionFramePositions=positions,
        collisionFrameOrientations=orientations,
        physicsClientId=client,
    )
    visual = pb.createVisualShapeArray(
        arrays["shapeTypes"],
        halfExtents=arrays["halfExtents"],
        radii=arrays["radii"],
        lengths=arrays["lengths"],
        rgbaColors=[list(spec.color)] * len(parts),
        visualFramePositions=positions,
        visualFrameOrientations=orientations,
        physicsClientId=client,
    )
    body = pb.createMultiBody(
        baseMass=0.0 if spec.fixed else spec.mass,
        baseCollisionShapeIndex=collision,
        baseVisualShapeIndex=visual,
        basePosition=pose[0],
        baseOrientation=pose[1],
        useMaximalCoordinates=True,
        physicsClientId=client,
    )
    pb.changeDynamics(
        body,
        -1,
        lateralFriction=spec.friction,
        rollingFriction=spec.rolling_friction,
        activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
        restitution=spec.restitution,
        physicsClientId=client,
    )
    return Model(name=name, body_id=body, cls=spec.cls, links={"base": -1}, fixed=spec.fixed)


def build_table(client: int, spec: TableSpec) -> Model:
    """The table: a fixed box whose top is at z = its height, centred on the world origin."""
    half = [s / 2 for s in spec.size]
    body = pb.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=pb.createCollisionShape(
            pb.GEOM_BOX, halfExtents=half, physicsClientId=client
        ),
        baseVisualShapeIndex=pb.createVisualShape(
            pb.GEOM_BOX, halfExtents=half, rgbaColor=spec.color, physicsClientId=client
        ),
        basePosition=(0.0, 0.0, half[2]),
        useMaximalCoordinates=True,
        physicsClientId=client,
    )
    pb.changeDynamics(body, -1, lateralFriction=spec.friction, physicsClientId=client)
    return Model(name="table", body_id=body, cls=spec.cls, links={"base": -1}, fixed=True)


def build_floor(client: int) -> Model:
    """A floor plane at z = 0, so that whatever falls off the table comes to rest."""
    body = pb.createMultiBody(
        baseMass=0.0,
        baseCollisionShapeIndex=pb.createCollisionShape(pb.GEOM_PLANE, physicsClientId=client),
        useMaximalCoordinates=True,
        physicsClientId=client,
    )
    return Model(name="floor", body_id=body, cls="knowrob:Floor", links={"base": -1}, fixed=True)
