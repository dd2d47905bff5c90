"""A world for a browser: the shapes, sizes and colours of its bodies as JSON, and the order in
which a pose frame lists them (vrdemo.web.poses).

The description depends on the world spec only, never on a seed: where each body stands is
what the pose frames say. A body is one link of one model (the hand has three: its palm and
two fingers), listed as frames.parquet lists them — models by name, each model's links by
PyBullet link index — so that a recorded step's frame rows, in file order, are a pose frame's
link poses as they are. Each body's parts are primitives placed in that link's frame (the
frame whose pose frames.parquet logs). Particle groups are listed by name with their count,
radius and colour, as particles.parquet lists them.

The same function serves the live demonstration (a World's spec) and the studio's replays (the
spec an episode recorded in meta.json), so both draw a world the same way.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from vrdemo.sim.spec import (
    Box,
    Cylinder,
    HandSpec,
    Sphere,
    TableSpec,
    WorldSpec,
    shape_parts,
)

#: Bumped when the description's fields change (the page checks it).
SCENE_VERSION = 1
FLOOR_COLOR = (0.82, 0.82, 0.8, 1.0)
#: The hand's colours (vrdemo.sim.hand builds it with these).
PALM_COLOR = (0.9, 0.7, 0.6, 1.0)
FINGER_COLOR = (0.8, 0.6, 0.5, 1.0)
#: Link order of the hand in frames.parquet (PyBullet link index: base -1, fingers 0 and 1).
HAND_LINKS = ("base", "finger_left", "finger_right")

Vec3 = tuple[float, float, float]


def quaternion_from_rpy(rpy: Vec3) -> tuple[float, float, float, float]:
    """The xyzw quaternion of roll, pitch, yaw about fixed x, y, z (Bullet's convention)."""
    roll, pitch, yaw = (a / 2 for a in rpy)
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return (
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy,
        cr * cp * cy + sr * sp * sy,
    )


@dataclass(frozen=True)
class BodyRef:
    """One entry of a pose frame's link list."""

    model: str
    link: str


def _part(
    name: str, part: Box | Cylinder | Sphere, color: tuple[float, ...], offset: Vec3 | None = None
) -> dict[str, Any]:
    where = offset if offset is not None else part.offset
    entry: dict[str, Any] = {
        "name": name,
        "type": part.type,
        "offset": list(where),
        "quaternion": list(quaternion_from_rpy(part.rpy)),
        "color": list(color),
    }
    if isinstance(part, Box):
        entry["size"] = list(part.size)
    elif isinstance(part, Cylinder):
        entry.update(radius=part.radius, length=part.length)
    else:
        entry["radius"] = part.radius
    return entry


def _table(spec: TableSpec) -> list[dict[str, Any]]:
    # The table's body frame is its centre (vrdemo.sim.scene.build_table).
    return [_part("top", Box(type="box", size=spec.size), spec.color)]


def _floor() -> list[dict[str, Any]]:
    return [{"name": "plane", "type": "plane", "size": [6.0, 6.0], "color": list(FLOOR_COLOR)}]


def _hand(spec: HandSpec) -> dict[str, list[dict[str, Any]]]:
    palm = Box(type="box", size=spec.palm_size)
    finger = Box(type="box", size=spec.finger_size)
    return {
        "base": [_part("palm", palm, PALM_COLOR)],
        "finger_left": [_part("finger", finger, FINGER_COLOR)],
        "finger_right": [_part("finger", finger, FINGER_COLOR)],
    }


def _model_links(spec: WorldSpec) -> dict[str, dict[str, list[dict[str, Any]]]]:
    """Per model, per link (in link index order), the parts drawn in that link's frame."""
    models: dict[str, dict[str, list[dict[str, Any]]]] = {
        "floor": {"base": _floor()},
        "table": {"base": _table(spec.table)},
        "hand": _hand(spec.hand),
    }
    for name, obj in spec.objects.items():
        parts = [_part(part_name, p, obj.color) for part_name, p in shape_parts(obj.shape).items()]
        models[name] = {"base": parts}
    return models


def body_layout(spec: WorldSpec) -> list[BodyRef]:
    """The links of a pose frame, in frames.parquet's order (models by name, links by index)."""
    models = _model_links(spec)
    return [BodyRef(model, link) for model in sorted(models) for link in models[model]]


def scene_description(spec: WorldSpec, instruction: str = "") -> dict[str, Any]:
    """The world as JSON for the page's `WorldView` (vrdemo/web/static/js/world.js)."""
    models = _model_links(spec)
    classes = {"floor": "knowrob:Floor", "table": spec.table.cls, "hand": spec.hand.cls}
    classes.update({name: obj.cls for name, obj in spec.objects.items()})
    bodies = [
        {
            "model": ref.model,
            "link": ref.link,
            "class": classes[ref.model],
            "parts": models[ref.model][ref.link],
        }
        for ref in body_layout(spec)
    ]
    particles = [
        {
            "group": name,
            "class": group.cls,
            "count": group.count,
            "radius": group.radius,
            "color": list(group.color),
        }
        for name, group in sorted(spec.particles.items())
    ]
    return {
        "version": SCENE_VERSION,
        "name": spec.name,
        "instruction": instruction,
        "dt": spec.physics.dt,
        "table_top": spec.table.size[2],
        "bodies": bodies,
        "particles": particles,
    }
