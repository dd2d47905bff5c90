"""The shipped vocabulary: classes of objects and events, and the properties the recorder writes."""

from pathlib import Path

ONTOLOGY_PATH = Path(__file__).with_name("vrdemo.ttl")
