"""The studio: a dataset in the browser (`vrdemo studio`; docs/studio.md).

Its episodes with their measured outcomes, an episode's 3D replay from its recorded frames
and particles with its event timeline, a query console whose answers and failed episodes
open their explanations (vrdemo.logic.explain), and the paper's figures. Built on the shared
web core, vrdemo.web: its server, its scene description and pose frames, its three.js view.
"""

from vrdemo.studio.app import create_studio_app

__all__ = ["create_studio_app"]
