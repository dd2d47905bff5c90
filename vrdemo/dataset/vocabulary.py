"""The event vocabulary: the namespaces, classes and properties of an episode's event graph.

The recorder writes these (docs/events.md), the knowledge base and the exports read them;
this module is the one place that spells them. Classes and properties are CURIEs, as
meta.json and the recorder's events name them; :func:`expand` gives the full IRI. The
vocabulary is KnowRob's, so that the paper's rules carry over; ``vrdemo:`` adds the two
properties that tie an individual to the raw data, and ``vrlog:`` holds the individuals.
Strings only: the recorder turns them into rdflib terms, the knowledge base into its own.
"""

from __future__ import annotations

from typing import Final

KNOWROB: Final = "http://knowrob.org/kb/knowrob.owl#"
KNOWROB_SIM: Final = "http://knowrob.org/kb/knowrob_sim.owl#"
VRDEMO: Final = "http://vrdemo.org/kb/vrdemo.owl#"
VRLOG: Final = "http://vrdemo.org/kb/log#"

PREFIXES: Final = {"knowrob": KNOWROB, "knowrob_sim": KNOWROB_SIM, "vrdemo": VRDEMO, "vrlog": VRLOG}
"""The prefixes of the event graphs, as events.ttl binds them and answers print them."""

# -- classes -------------------------------------------------------------------------------
ROBOT_EXPERIMENT: Final = "knowrob:RobotExperiment"  # the episode
GRASPING: Final = "knowrob:GraspingSomething"  # fingers in contact with an object
PARTICLE_TRANSLATION: Final = "knowrob_sim:ParticleTranslation"  # particles leave a holder
TOUCHING: Final = "knowrob_sim:TouchingSituation"  # two objects in contact
SUPPORTING: Final = "knowrob_sim:SupportingSituation"  # one object resting on another
EVENT_CLASSES: Final = (GRASPING, PARTICLE_TRANSLATION, TOUCHING, SUPPORTING)

# -- properties ----------------------------------------------------------------------------
SUB_ACTION: Final = "knowrob:subAction"  # episode -> each of its events
START_TIME: Final = "knowrob:startTime"  # seconds (xsd:double) of simulation time
END_TIME: Final = "knowrob:endTime"
TASK_CONTEXT: Final = "knowrob:taskContext"  # the episode's instruction
OBJECT_ACTED_ON: Final = "knowrob:objectActedOn"
PERFORMED_BY: Final = "knowrob:performedBy"
PARTICLE_TYPE: Final = "knowrob:particleType"  # the particle group of a translation
IN_CONTACT: Final = "knowrob_sim:inContact"  # the two objects of a touch
IS_SUPPORTED: Final = "knowrob_sim:isSupported"  # the object resting on top
IS_SUPPORTING: Final = "knowrob_sim:isSupporting"  # the object underneath
MODEL_NAME: Final = "vrdemo:modelName"  # an individual's name in frames/particles.parquet
PARTICLE_COUNT: Final = "vrdemo:particleCount"  # a group's size, or particles in an event

ROLES: Final = (
    OBJECT_ACTED_ON,
    PERFORMED_BY,
    PARTICLE_TYPE,
    IS_SUPPORTED,
    IS_SUPPORTING,
    IN_CONTACT,
)
"""The properties that name an event's participants, in the order exports list them."""


def expand(curie: str) -> str:
    """``knowrob:Spatula`` -> its full IRI; a CURIE with an unknown prefix is a ValueError."""
    prefix, sep, local = curie.partition(":")
    if not sep or prefix not in PREFIXES:
        raise ValueError(f"{curie!r} is not a CURIE with one of the prefixes {sorted(PREFIXES)}")
    return PREFIXES[prefix] + local


def episode_name(scenario: str, episode_id: str) -> str:
    """The episode's name, ``pancake_000003``: its IRI's local name."""
    return f"{scenario}_{episode_id}"


def episode_iri(scenario: str, episode_id: str) -> str:
    """``http://vrdemo.org/kb/log#pancake_000003``, the IRI events.ttl and meta.json give."""
    return VRLOG + episode_name(scenario, episode_id)


def individual_iri(scenario: str, episode_id: str, local: str) -> str:
    """An individual of an episode: a model, a particle group (``…_spatula``) or an event
    (``…_TouchingSituation_3``)."""
    return VRLOG + f"{episode_name(scenario, episode_id)}_{local}"
