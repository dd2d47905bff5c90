"""The web core in a real browser: the page draws a live world from the channel."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from browser import canvas_is_drawn

from vrdemo.sim import World, load_world_spec
from vrdemo.web.channel import Channel
from vrdemo.web.poses import live_frame
from vrdemo.web.scene import body_layout, scene_description
from vrdemo.web.server import WebServer, create_app

WORLDS = Path(__file__).resolve().parents[2] / "worlds"


def test_view_draws_the_world_and_follows_frames(browser: Any) -> None:
    spec = load_world_spec(WORLDS / "pizza.yaml").with_particle_counts(
        sauce=10, cheese=5, champignon=5
    )
    channel = Channel()
    layout = body_layout(spec)
    with (
        World.build(spec, seed=2) as world,
        WebServer(create_app(channel, {"/": "view.html"}), port=0) as server,
    ):
        channel.publish("scene", {"type": "scene", "scene": scene_description(spec)})
        channel.publish("frame", live_frame(world, layout))
        page = browser.new_page(viewport={"width": 640, "height": 420})
        errors: list[str] = []
        page.on("pageerror", lambda error: errors.append(str(error)))
        page.goto(server.url)
        page.wait_for_function("window.vrdemo && window.vrdemo.view.stats.frames > 0")
        page.wait_for_function("window.vrdemo.view.stats.drawn > 0")
        assert canvas_is_drawn(page)
        # The drawn hand stands where the physics has it, and moves with the next frame.
        hand = page.evaluate("window.vrdemo.view.body('hand').position.toArray()")
        assert hand == pytest.approx(world.hand.pose()[0], abs=1e-5)
        position, orientation, _ = world.hand.target
        world.hand.set_target((position[0] + 0.1, position[1], position[2]), orientation, 0.0)
        for _ in range(60):
            world.step()
        channel.publish("frame", live_frame(world, layout))
        page.wait_for_function(
            "(x) => Math.abs(window.vrdemo.view.body('hand').position.x - x) < 1e-4",
            arg=world.hand.pose()[0][0],
        )
        clouds = page.evaluate("window.vrdemo.view.clouds.map((c) => c.geometry.drawRange.count)")
        assert clouds == [5, 5, 10]  # champignon, cheese, sauce: by name
        assert errors == []
        page.close()
