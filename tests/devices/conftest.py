from __future__ import annotations

import pytest
from live_helpers import world_spec

from vrdemo.sim import WorldSpec


@pytest.fixture
def cup_spec() -> WorldSpec:
    return world_spec("cup")
