"""Every threshold of event detection, in one place (documented in docs/events.md).

Contacts in a physics engine flicker: a resting object loses and regains contact for a
step or two, a sliding one bounces. Detection samples the world at `detect_rate_hz`;
a relation that holds in consecutive samples becomes one interval, gaps shorter than
`merge_gap_s` are closed, and intervals shorter than `min_duration_s` are dropped.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Thresholds:
    # Contacts and particle positions are sampled this often (Hz of simulation time).
    detect_rate_hz: float = 10.0
    # Two intervals of the same relation closer than this are one interval (seconds).
    merge_gap_s: float = 0.25
    # Intervals shorter than this are flicker and dropped (seconds). A single sample
    # lasts one detection period (0.1 s at 10 Hz), so this drops one-sample blips.
    min_duration_s: float = 0.15
    # A contact is a support when its normal (pointing from the lower object to the upper)
    # is within acos(0.8) ~ 37 degrees of straight up.
    support_normal_min_z: float = 0.8
    # A contact counts only when its distance is at most this (metres); PyBullet reports
    # points up to the contact breaking threshold apart, which are near misses.
    contact_max_distance_m: float = 0.001
    # A particle has left a container once its centre is this many particle radii outside
    # the container's bounding box (hysteresis against particles resting at the rim).
    leave_margin_radii: float = 2.0
    # Particle translations of one group from one holder closer in time than this are one
    # event: a pour is a stream of particles with short pauses (seconds).
    translation_merge_gap_s: float = 0.5


DEFAULT_THRESHOLDS = Thresholds()
