"""The studio's web app: the page, its assets, and the JSON API it reads, on vrdemo.web.

    GET  /                                   the page (vrdemo/studio/static/index.html)
    GET  /studio/…, /static/…                the studio's assets, the web core's (three.js)
    GET  /api/episodes                       every episode: scenario, demonstrator, outcome
    GET  /api/episodes/{episode}/scene       the recorded world as a scene description
    GET  /api/episodes/{episode}/frames      its pose frames, one binary blob (vrdemo.web.poses)
    GET  /api/episodes/{episode}/events      its event timeline
    GET  /api/rules                          the rule files the console offers
    POST /api/query    {"rules": [...], "goal": "..."}   the answers (or the error and caret)
    POST /api/explain  {"rules": [...], "goal": "..."}   the explanation (vrdemo.logic.explain)
    GET  /api/figures/{kind}.png[?episode=…]  shapes, pour or sauce (vrdemo.viz)

``{episode}`` is the key the listing gives (``pancake/000003``) or any name of the episode:
``pancake_000003``, the CURIE ``vrlog:pancake_000003``, the IRI (its ``#`` written ``%23``),
or the folder id with ``?scenario=`` where ids repeat; an unknown name is a 404 listing close
matches. It is looked up among the episodes found: nothing a request says becomes a path.
Files are served only from the two asset folders (Starlette's StaticFiles refuses paths that
leave them).
"""

from __future__ import annotations

import io
import threading
from collections import OrderedDict
from pathlib import Path
from typing import Any

from fastapi import FastAPI, HTTPException
from fastapi.responses import FileResponse, JSONResponse, Response
from pydantic import BaseModel

from vrdemo.kb import KnowledgeBase
from vrdemo.logic.explain import term_text
from vrdemo.logic.terms import IRI
from vrdemo.studio.console import Console, UnknownRules
from vrdemo.studio.episodes import (
    Replay,
    ReplayError,
    StudioData,
    UnknownEpisode,
    episode_key,
)
from vrdemo.web.server import create_app, mount_assets

STATIC = Path(__file__).resolve().parent / "static"
FIGURES = ("shapes", "pour", "sauce")
KEPT_REPLAYS = 8


class Ask(BaseModel):
    rules: list[str]
    goal: str


class Studio:
    """The dataset, the console and the caches behind the app."""

    def __init__(self, data: Path, rules: Path) -> None:
        self.data = StudioData(data, KnowledgeBase.open(data))
        iris = {e.iri: key for key, e in self.data.episodes.items()}
        self.console = Console(data, rules, iris)
        self.replays: OrderedDict[str, Replay] = OrderedDict()
        self.figures: dict[tuple[str, str | None], bytes] = {}
        self.lock = threading.Lock()  # replays and figures read files and draw one at a time

    def replay(self, key: str) -> Replay:
        with self.lock:
            found = self.replays.get(key)
            if found is None:
                found = self.replays[key] = self.data.replay(key)
                while len(self.replays) > KEPT_REPLAYS:
                    self.replays.popitem(last=False)
            self.replays.move_to_end(key)
            return found

    def why(self, key: str) -> dict[str, Any] | None:
        """What explains an episode's outcome: its scenario's success rule, when the
        console has a rule file named after the scenario."""
        episode = self.data.episode(key)
        name = f"{episode.scenario}.dl"
        if name not in self.console.files:
            return None
        return {
            "rules": [name],
            "goal": f"{episode.scenario}_success({term_text(IRI(episode.iri))})",
        }

    def figure(self, kind: str, episode: str | None) -> bytes:
        from vrdemo.viz.plots import PlotRequest, draw, open_knowledge_base

        with self.lock:
            found = self.figures.get((kind, episode))
            if found is not None:
                return found
            chosen = self.data.episode(episode) if episode is not None else None
            request = PlotRequest(
                kind,
                self.data.root,
                Path("figure.png"),  # not written: the figure is drawn into memory
                episode=chosen.id if chosen else None,
                scenario=chosen.scenario if chosen else None,
            )
            plot = draw(open_knowledge_base(self.data.root, []), request)
            buffer = io.BytesIO()
            plot.figure.savefig(buffer, format="png")
            found = self.figures[(kind, episode)] = buffer.getvalue()
            return found


def create_studio_app(data: Path, rules: Path) -> FastAPI:
    """The studio over the dataset at ``data`` (raises DatasetError for a bad one), its
    console offering the rule files of ``rules``."""
    studio = Studio(data, rules)
    app = create_app()
    mount_assets(app, "/studio", STATIC)
    app.state.studio = studio

    @app.get("/", include_in_schema=False)
    def page() -> FileResponse:
        return FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})

    @app.get("/api/episodes")
    def episodes() -> list[dict[str, Any]]:
        out = studio.data.listing()
        for row in out:
            row["why"] = studio.why(row["key"]) if row["success"] is False else None
        return out

    def key(episode: str, scenario: str | None) -> str:
        return episode_key(studio.data.episode(episode, scenario))

    @app.get("/api/episodes/{episode:path}/scene")
    def scene(episode: str, scenario: str | None = None) -> dict[str, Any]:
        replay = studio.replay(key(episode, scenario))
        return {"scene": replay.scene, "frames": replay.count, "world": replay.world}

    @app.get("/api/episodes/{episode:path}/frames")
    def frames(episode: str, scenario: str | None = None) -> Response:
        replay = studio.replay(key(episode, scenario))
        return Response(replay.frames, media_type="application/octet-stream")

    @app.get("/api/episodes/{episode:path}/events")
    def events(episode: str, scenario: str | None = None) -> list[dict[str, Any]]:
        return studio.data.events(key(episode, scenario))

    @app.get("/api/rules")
    def rules_offered() -> dict[str, Any]:
        return {"files": studio.console.rule_files()}

    @app.post("/api/query")
    def query(ask: Ask) -> dict[str, Any]:
        try:
            return studio.console.query(ask.rules, ask.goal)
        except UnknownRules as error:
            raise HTTPException(400, str(error)) from None

    @app.post("/api/explain")
    def explain(ask: Ask) -> dict[str, Any]:
        try:
            return studio.console.explain(ask.rules, ask.goal)
        except UnknownRules as error:
            raise HTTPException(400, str(error)) from None

    @app.get("/api/figures/{kind}.png")
    def figure(kind: str, episode: str | None = None, scenario: str | None = None) -> Response:
        from vrdemo.viz import VizError

        if kind not in FIGURES:
            raise HTTPException(404, f"no figure {kind!r}; the figures are {', '.join(FIGURES)}")
        try:
            png = studio.figure(kind, None if episode is None else key(episode, scenario))
        except VizError as error:
            return JSONResponse({"detail": str(error)}, status_code=404)
        return Response(png, media_type="image/png")

    @app.exception_handler(ReplayError)
    def unreadable_episode(_: Any, error: ReplayError) -> JSONResponse:
        return JSONResponse({"detail": str(error)}, status_code=422)

    @app.exception_handler(UnknownEpisode)
    def unknown_episode(_: Any, error: UnknownEpisode) -> JSONResponse:
        return JSONResponse({"detail": str(error)}, status_code=404)

    return app
