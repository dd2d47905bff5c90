"""Time points as KnowRob writes them: seconds in a literal or in a TimePoint IRI's local name.

KnowRob event graphs give ``knowrob:startTime``/``knowrob:endTime`` either as numbers
(``xsd:double``, as vrdemo records them) or as TimePoint individuals whose local name holds
the seconds: ``…#timepoint_1377766200`` (an integer), ``…#timepoint_8.280`` (trailing zeros),
``…#timepoint_0.333334``. The class is spelled ``knowrob:TimePoint`` or ``knowrob:Timepoint``
depending on the exporter, and a few files also give ``knowrob:timeValue``; the local name is
read whatever the type, so an untyped time point still has a time.
"""

from __future__ import annotations

import math
import re

from vrdemo.logic.terms import IRI, String, Term

_TIMEPOINT_NAME = re.compile(
    r"[#/]timepoint_([-+]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][-+]?\d+)?)$", re.IGNORECASE
)


def timepoint_seconds(iri: str) -> float | None:
    """Seconds encoded in a TimePoint IRI's local name, or None if it is not one."""
    found = _TIMEPOINT_NAME.search(iri)
    return None if found is None else float(found.group(1))


def literal_seconds(value: Term) -> float | None:
    """Seconds held by a decoded literal: a number, or a string holding one (KnowRob's
    ``knowrob:timeStart "11.603"^^xsd:string`` on experiment individuals); else None."""
    if type(value) is int or type(value) is float:
        seconds = float(value)
    elif type(value) is String:
        try:
            seconds = float(value)
        except ValueError:
            return None
    else:
        return None
    return seconds if math.isfinite(seconds) else None


def node_seconds(node: Term, time_values: tuple[Term, ...] = ()) -> float | None:
    """Seconds of a time node: a literal, or an IRI with ``knowrob:timeValue`` values
    (``time_values``, preferred when numeric) or a ``timepoint_<seconds>`` local name."""
    if type(node) is IRI:
        for value in time_values:
            seconds = literal_seconds(value)
            if seconds is not None:
                return seconds
        return timepoint_seconds(node)
    return literal_seconds(node)
