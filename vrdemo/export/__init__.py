"""Offline dataset export: LeRobot v3.0, robomimic HDF5, NEEMs for KnowRob 2, the event
graphs as one RDF file, an events table.

Each export reads a recorded dataset through vrdemo.kb (its episode list) with pyarrow,
DuckDB and rdflib, one episode at a time, and writes atomically (vrdemo.export.atomic).
"""

from vrdemo.export.events import export_events
from vrdemo.export.lerobot import export_lerobot
from vrdemo.export.neem import check_neem, export_neem
from vrdemo.export.robomimic import export_robomimic
from vrdemo.export.source import ExportError
from vrdemo.export.summary import ExportSummary
from vrdemo.export.triples import export_triples

__all__ = [
    "ExportError",
    "ExportSummary",
    "check_neem",
    "export_events",
    "export_lerobot",
    "export_neem",
    "export_robomimic",
    "export_triples",
]
