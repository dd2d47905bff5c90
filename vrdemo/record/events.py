"""The events the recorder writes: a class, an interval in steps, and the objects' roles."""

from __future__ import annotations

from dataclasses import dataclass

GRASPING = "knowrob:GraspingSomething"
PARTICLE_TRANSLATION = "knowrob_sim:ParticleTranslation"
TOUCHING = "knowrob_sim:TouchingSituation"
SUPPORTING = "knowrob_sim:SupportingSituation"

OBJECT_ACTED_ON = "knowrob:objectActedOn"
PERFORMED_BY = "knowrob:performedBy"
PARTICLE_TYPE = "knowrob:particleType"
IN_CONTACT = "knowrob_sim:inContact"
IS_SUPPORTED = "knowrob_sim:isSupported"  # the object resting on top
IS_SUPPORTING = "knowrob_sim:isSupporting"  # the object underneath
PARTICLE_COUNT = "vrdemo:particleCount"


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
