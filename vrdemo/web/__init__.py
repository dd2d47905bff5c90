"""The web core shared by the browser demonstration device and the studio (docs/web.md).

- vrdemo.web.server: `create_app`, `WebServer` (uvicorn in a thread; `PortInUse`),
  `mount_assets` (static files from one folder only).
- vrdemo.web.channel: `Channel`, the websocket between the program's thread and its pages.
- vrdemo.web.scene: `scene_description(spec)`, a world's shapes for the page, and
  `body_layout(spec)`, the order of a pose frame's links.
- vrdemo.web.poses: `pack_frame` / `live_frame`, pose frames as binary float32 messages.
- static/js/world.js: `WorldView`, which draws a scene description and its pose frames with
  three.js (vendored in static/vendor/three, MIT).
"""

THREE_VERSION = "0.187.0"
