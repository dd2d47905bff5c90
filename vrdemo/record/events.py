"""The events the recorder writes: a class, an interval in steps, and the objects' roles
(CURIEs of vrdemo.dataset.vocabulary)."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, order=True)
class Event:
    start: int  # first step (inclusive)
    end: int  # last step (exclusive)
    cls: str  # CURIE of the event class
    # (property CURIE, object or particle group name), in a fixed order
    roles: tuple[tuple[str, str], ...]
    # (property CURIE, integer value), e.g. the number of particles translated
    counts: tuple[tuple[str, int], ...] = ()

    def objects(self, prop: str) -> list[str]:
        return [name for p, name in self.roles if p == prop]
