"""Each event type appears where the physics of a controlled scene says it should."""

from __future__ import annotations

from vrdemo.dataset import vocabulary as vocab
from vrdemo.record.episode import RecordSettings
from vrdemo.record.thresholds import Thresholds


def _of(recording, cls, **roles):
    found = []
    for event in recording.events:
        if event.cls == cls and all(
            sorted(event.objects(prop)) == sorted(names) for prop, names in roles.items()
        ):
            found.append(event)
    return found


def _seconds(world, event):
    return event.start * world.dt, event.end * world.dt


def test_particles_leaving_a_turned_cup_are_one_translation(record_scene) -> None:
    world, rec = record_scene("pour")
    (pour,) = _of(
        rec,
        vocab.PARTICLE_TRANSLATION,
        **{vocab.PARTICLE_TYPE: ["sauce"], vocab.OBJECT_ACTED_ON: ["cup"]},
    )
    start, end = _seconds(world, pour)
    assert 0.5 < start < end <= 1.5  # the cup turns over between 0.5 s and 1.0 s
    assert dict(pour.counts)[vocab.PARTICLE_COUNT] == 16


def test_no_translation_when_the_cup_barely_tilts(record_scene) -> None:
    _, rec = record_scene("pour", tilt_deg=20.0)
    assert _of(rec, vocab.PARTICLE_TRANSLATION) == []


def test_particles_falling_off_a_tool_are_a_translation_from_the_tool(record_scene) -> None:
    world, rec = record_scene("spoon")
    (fall,) = _of(rec, vocab.PARTICLE_TRANSLATION, **{vocab.OBJECT_ACTED_ON: ["spoon"]})
    assert fall.objects(vocab.PARTICLE_TYPE) == ["cheese"]
    assert _seconds(world, fall)[0] > 0.5


def test_particles_rest_in_the_cup_then_on_the_table(record_scene) -> None:
    _, rec = record_scene("pour")
    (in_cup,) = _of(
        rec, vocab.SUPPORTING, **{vocab.IS_SUPPORTED: ["sauce"], vocab.IS_SUPPORTING: ["cup"]}
    )
    (on_table,) = _of(
        rec, vocab.SUPPORTING, **{vocab.IS_SUPPORTED: ["sauce"], vocab.IS_SUPPORTING: ["table"]}
    )
    assert in_cup.start == rec.detect_every
    assert in_cup.end <= on_table.start
    assert on_table.end == rec.steps
    # A support is also a touching of the same two objects (SupportingSituation ⊑ Touching).
    assert sorted(on_table.objects(vocab.IN_CONTACT)) == ["sauce", "table"]


def test_fingers_on_a_block_are_a_grasp_by_the_hand(record_scene) -> None:
    world, rec = record_scene("grasp")
    (grasp,) = _of(rec, vocab.GRASPING, **{vocab.OBJECT_ACTED_ON: ["block"]})
    assert grasp.objects(vocab.PERFORMED_BY) == ["hand"]
    start, end = _seconds(world, grasp)
    assert 0.5 <= start <= 0.6 and 1.5 <= end <= 1.6  # the fingers close from 0.5 s to 1.5 s
    (touch,) = _of(rec, vocab.TOUCHING, **{vocab.IN_CONTACT: ["block", "hand"]})
    assert (touch.start, touch.end) == (grasp.start, grasp.end)


def test_touching_has_exactly_two_objects_and_a_particle_group_is_one(record_scene) -> None:
    _, rec = record_scene("pour")
    touching = _of(rec, vocab.TOUCHING)
    assert touching
    for event in touching:
        assert len(event.objects(vocab.IN_CONTACT)) == 2
    pairs = {tuple(e.objects(vocab.IN_CONTACT)): e for e in touching}
    assert ("cup", "sauce") in pairs and ("sauce", "table") in pairs
    # Every one of the 16 particles touched the cup and, poured out, the table.
    assert dict(pairs["sauce", "table"].counts) == {vocab.PARTICLE_COUNT: 16}
    assert dict(pairs["cup", "sauce"].counts) == {vocab.PARTICLE_COUNT: 16}


def test_touching_counts_only_the_particles_that_touched(record_scene) -> None:
    _, rec = record_scene("pour", tilt_deg=20.0)  # nothing pours; nothing reaches the table
    (in_cup,) = _of(rec, vocab.TOUCHING, **{vocab.IN_CONTACT: ["cup", "sauce"]})
    assert dict(in_cup.counts) == {vocab.PARTICLE_COUNT: 16}
    assert _of(rec, vocab.TOUCHING, **{vocab.IN_CONTACT: ["sauce", "table"]}) == []


def test_touching_between_two_models_has_no_particle_count(record_scene) -> None:
    _, rec = record_scene("grasp")
    (touch,) = _of(rec, vocab.TOUCHING, **{vocab.IN_CONTACT: ["block", "table"]})
    assert touch.counts == ()


def test_block_resting_on_the_table_is_supported_all_episode(record_scene) -> None:
    _, rec = record_scene("grasp")
    (rest,) = _of(rec, vocab.SUPPORTING, **{vocab.IS_SUPPORTED: ["block"]})
    assert rest.objects(vocab.IS_SUPPORTING) == ["table"]
    assert rest.start == rec.detect_every and rest.end == rec.steps  # from the first sample on


def test_flickering_fingers_still_make_one_grasp(record_scene) -> None:
    # The fingers open for two samples (0.1 s) of every six: gaps below merge_gap_s.
    world, rec = record_scene("flicker")
    (grasp,) = _of(rec, vocab.GRASPING)
    start, end = _seconds(world, grasp)
    assert start < 0.7 and end > 1.4


def test_without_debouncing_the_same_flicker_splits_the_grasp(record_scene) -> None:
    raw = RecordSettings(thresholds=Thresholds(merge_gap_s=0.0, min_duration_s=0.0))
    _, rec = record_scene("flicker", settings=raw)
    assert len(_of(rec, vocab.GRASPING)) >= 3


def test_the_hand_is_never_part_of_a_support(record_scene) -> None:
    _, rec = record_scene("grasp")
    for event in _of(rec, vocab.SUPPORTING):
        assert "hand" not in event.objects(vocab.IN_CONTACT)
