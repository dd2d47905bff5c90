"""The browser device: a page served by vrdemo on the web core (vrdemo.web), for a person on
a machine without a display (a server, a container) demonstrating from a laptop's browser.

The page (vrdemo/web/static/demonstrate.html) draws the world live from pose frames, shows the
hand's target as a gizmo to drag (and turn), grip and save/discard/restart buttons, the
instruction and the take's clock; the keys work as in the PyBullet window while the page has
focus. What it sends (JSON over the channel):

- `{"type": "keys", "held": [...], "stamp": ms}`: the keys held now (vrdemo.devices.keys);
- `{"type": "press", "key": "Enter", "stamp": ms}`: a key pressed (Enter, Backspace, r,
  Escape, space);
- `{"type": "target", "position": [x, y, z], "quaternion": [x, y, z, w], "stamp": ms}`: the
  gizmo dragged to a pose;
- `{"type": "grip", "value": 0..1}`: the grip button;
- `{"type": "event", "event": "save" | "discard" | "restart" | "quit"}`: a button;
- `{"type": "shown"}`: the page has drawn the take's world (its first frame after the scene).

`stamp` is the page's clock (milliseconds since the epoch), kept for the latency benchmark.
With no page connected, or until a page has drawn the take's world, the take is paused (the
physics waits: its clock starts once the person sees the world, as the window's does) and
goes on when a page comes (back); several pages may watch one take, and each may drive it.
"""

from __future__ import annotations

import time
from typing import Any

from vrdemo.devices.base import Control, Pose, Status, Take, TakeEvent
from vrdemo.devices.keys import HELP_LINES, KeyState
from vrdemo.devices.teleop import clamp_to_workspace
from vrdemo.web.channel import Channel
from vrdemo.web.poses import live_frame
from vrdemo.web.scene import BodyRef, body_layout, scene_description
from vrdemo.web.server import WebServer, create_app

BUTTON_EVENTS = {event.value: event for event in TakeEvent}


def _perf_time(stamp_ms: Any) -> float | None:
    """A page's epoch milliseconds as a perf_counter() time (same machine or close clocks)."""
    if not isinstance(stamp_ms, int | float):
        return None
    return time.perf_counter() - (time.time() - float(stamp_ms) / 1000.0)


def _pose(message: dict[str, Any]) -> Pose | None:
    position, quaternion = message.get("position"), message.get("quaternion")
    try:
        x, y, z = (float(v) for v in position)  # type: ignore[union-attr]
        qx, qy, qz, qw = (float(v) for v in quaternion)  # type: ignore[union-attr]
    except (TypeError, ValueError):
        return None
    norm = (qx * qx + qy * qy + qz * qz + qw * qw) ** 0.5
    if norm == 0 or norm != norm:  # zero or NaN
        return None
    return clamp_to_workspace((x, y, z)), (qx / norm, qy / norm, qz / norm, qw / norm)


class BrowserDevice:
    name = "browser"

    def __init__(self, host: str = "127.0.0.1", port: int = 8080) -> None:
        self.channel = Channel()
        app = create_app(self.channel, pages={"/": "demonstrate.html"})
        self.server = WebServer(app, host, port).start()  # PortInUse names the port
        self._take: Take | None = None
        self._layout: list[BodyRef] = []
        self._keys = KeyState()
        self._held: set[str] = set()
        self._shown = False  # a page has drawn the take's world since it began (or came back)

    @property
    def url(self) -> str:
        return self.server.url

    def begin(self, take: Take) -> None:
        self._take = take
        self._keys = KeyState()
        self._held = set()
        self._shown = False
        spec = take.world.spec
        self._layout = body_layout(spec)
        description = scene_description(spec, take.instruction)
        self.channel.publish("scene", {"type": "scene", "scene": description, "help": HELP_LINES})
        self.channel.publish("frame", live_frame(take.world, self._layout))

    def read(self) -> Control:
        pose: Pose | None = None
        pressed: list[str] = []
        events: set[TakeEvent] = set()
        stamp: float | None = None
        held = set(self._held)
        for message in self.channel.poll():
            kind = message["type"]
            if kind == "keys" and isinstance(message.get("held"), list):
                self._held = {str(k) for k in message["held"]}
                held |= self._held
            elif kind == "press" and isinstance(message.get("key"), str):
                pressed.append(message["key"])
            elif kind == "target":
                pose = _pose(message) or pose
            elif kind == "grip" and isinstance(message.get("value"), int | float):
                self._keys.grip = min(1.0, max(0.0, float(message["value"])))
            elif kind == "event" and message.get("event") in BUTTON_EVENTS:
                events.add(BUTTON_EVENTS[message["event"]])
            elif kind == "shown":
                self._shown = True
            elif kind == "disconnected":
                self._held = set()  # a page that left holds no keys
            stamp = _perf_time(message.get("stamp")) or stamp
        if self.channel.pages == 0:
            self._shown = False  # the page that comes (back) says when it has drawn the world
        control = self._keys.control(held, pressed, stamp)
        events |= control.events
        if not self._shown and not events:
            # The take's clock starts once the person sees its world, drawn in full (as the
            # window's): no page, or one that has not yet drawn the take's first frame.
            return Control(paused=True)
        if pose is not None:
            return Control(pose=pose, grip=control.grip, events=frozenset(events), stamp=stamp)
        return Control(
            linear=control.linear,
            angular=control.angular,
            grip=control.grip,
            events=frozenset(events),
            stamp=stamp,
        )

    def show(self, status: Status) -> None:
        if self._take is None:
            return
        self.channel.publish("frame", live_frame(self._take.world, self._layout))
        position, orientation = status.target
        self.channel.publish(
            "status",
            {
                "type": "status",
                "take": status.take,
                "t": status.sim_seconds,
                "max_seconds": status.max_seconds,
                "realtime_factor": status.realtime_factor,
                "grip": status.grip,
                "holding": status.holding,
                "state": status.state,
                "target": {"position": list(position), "quaternion": list(orientation)},
            },
        )

    def end(self, outcome: str) -> None:
        self.channel.notify({"type": "ended", "outcome": outcome})

    def close(self) -> None:
        self.channel.notify({"type": "closed"})
        time.sleep(0.1)  # let the pages hear it
        self.server.stop()
