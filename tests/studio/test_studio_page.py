"""The studio in a real browser (headless Chromium, Playwright): the page loads and draws an
episode, the slider moves the scene, the console gives `vrdemo query`'s answers, an answer
and a failed episode open their explanations, and an event in one jumps the replay.

With VRDEMO_SCREENSHOTS=DIR the test saves its screenshots there (docs/img for docs/studio.md).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from browser import canvas_is_drawn
from served import SAMPLE

from vrdemo.dataset import Dataset
from vrdemo.kb import KnowledgeBase
from vrdemo.logic.values import shown
from vrdemo.web.server import WebServer

GOAL = "pancake_success(Ep), pancake_quality(Ep, Roundness)"


def screenshot(page: Any, name: str) -> None:
    folder = os.environ.get("VRDEMO_SCREENSHOTS")
    if folder:
        page.screenshot(path=str(Path(folder) / f"studio-{name}.png"))


def test_the_studio_replays_queries_and_explains(browser: Any, studio: WebServer) -> None:
    page = browser.new_page(viewport={"width": 1500, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(studio.url)
    page.wait_for_function("window.studio && window.studio.ready")
    outcomes = [(e.scenario, e.meta.success) for e in Dataset.open(SAMPLE).episodes.values()]
    failed = [scenario for scenario, success in outcomes if not success]
    rows = page.locator("#episode-table tbody tr")
    assert rows.count() == len(outcomes)
    # Choosing an episode draws it.
    page.click("#episode-table tr[data-key='pancake/000004']")
    page.wait_for_function(
        "studio.state.selected === 'pancake/000004' && studio.stats.firstFrameMs !== null"
    )
    assert canvas_is_drawn(page, "#view canvas")
    # The filters narrow the list.
    page.select_option("#filter-outcome", "false")
    assert rows.count() == len(failed)
    page.select_option("#filter-scenario", "pizza")
    assert rows.count() == failed.count("pizza")
    page.select_option("#filter-scenario", "")
    page.select_option("#filter-outcome", "")
    # Moving the slider moves the scene: the spatula is lifted by the end.
    spatula = "studio.view.pose('spatula').then((pose) => pose.position)"
    pixels = "studio.view.canvas.toDataURL()"
    before, drawn = page.evaluate(spatula), page.evaluate(pixels)
    page.locator("#slider").fill("400")
    page.wait_for_function("studio.state.frame === 400")
    page.wait_for_function(f"{pixels} !== {drawn!r}")
    assert page.evaluate(spatula) != before
    assert "t = 13.3" in page.inner_text("#clock")
    screenshot(page, "replay")
    # The console: the same answers as `vrdemo query`.
    page.fill("#goal", GOAL)
    page.click("#run")
    page.wait_for_selector("#answers tbody tr")
    kb = KnowledgeBase.open(SAMPLE)
    kb.consult(SAMPLE.parents[1] / "rules" / "pancake.dl")
    expected = [[shown(a["Ep"]), shown(a["Roundness"])] for a in kb.ask(GOAL)]
    cells = page.eval_on_selector_all(
        "#answers tbody tr",
        "rows => rows.map(r => [...r.cells].slice(0, 2).map(c => c.textContent))",
    )
    assert cells == expected
    # Clicking an answer selects its episode; its "why" opens the proof.
    page.click("#answers tbody tr:nth-child(2) td:first-child")
    page.wait_for_function("studio.state.selected === 'pancake/000005'")
    page.click("#answers tbody tr:nth-child(2) button.why")
    page.wait_for_selector("#explanation .verdict.ok")
    assert "holds: 1 answer" in page.inner_text("#explanation .verdict")
    assert "pancake_success(vrlog:pancake_000005)" in page.inner_text("#explanation")
    screenshot(page, "proof")
    # A failed episode's "why": the condition that failed, and its events jump the replay.
    page.click("#episode-table tr[data-key='pancake/000004'] button.why")
    page.wait_for_selector("#explanation .culprit")
    culprit = page.inner_text("#explanation .culprit")
    assert "It fails at \\+batter_spilled(vrlog:pancake_000004)" in culprit
    page.wait_for_function("studio.state.selected === 'pancake/000004' && studio.state.replay")
    page.locator("#explanation .culprit .chip", has_text="GraspingSomething_1").click()
    page.wait_for_function("Math.abs(studio.state.replay.times[studio.state.frame] - 1.6) < 0.04")
    screenshot(page, "why-not")
    # A mistake: its message and caret, in the console.
    page.click(".tabs button[data-tab=console]")
    page.fill("#goal", "pancake_success(Ep")
    page.click("#run")
    page.wait_for_selector("#query-error:not([hidden])")
    assert page.inner_text("#query-error").splitlines()[-1].strip() == "^"
    # The timeline: clicking an event jumps to its start.
    bar = page.locator("#timeline-svg rect.event").nth(5)
    iri = bar.get_attribute("data-iri")
    bar.click()
    start = page.evaluate(f"studio.state.events.find(e => e.iri === {iri!r}).start")
    shown_at = page.evaluate("studio.state.replay.times[studio.state.frame]")
    assert 0 <= start - shown_at < 1 / 30 + 1e-6  # the frame of its start
    # The paper's figures, as panels.
    page.click(".tabs button[data-tab=figures]")
    page.click("[data-figure=shapes]")
    page.wait_for_function("document.getElementById('figure').naturalWidth > 0")
    screenshot(page, "figures")
    assert errors == []
    page.close()
