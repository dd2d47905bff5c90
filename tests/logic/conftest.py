from __future__ import annotations

from collections.abc import Iterator

import pytest
from peer import SWIPL, SwiPeer


@pytest.fixture(scope="session")
def swi() -> Iterator[SwiPeer]:
    """One SWI-Prolog process for the whole session (skips the test when swipl is missing)."""
    if SWIPL is None:
        pytest.skip("swipl is not on PATH")
    peer = SwiPeer()
    yield peer
    peer.close()
