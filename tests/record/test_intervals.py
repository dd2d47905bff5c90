from vrdemo.record.intervals import Interval, debounce, merge_gaps, runs


def test_consecutive_samples_become_one_interval_covering_their_periods() -> None:
    assert runs([0, 12, 24, 60, 72], period=12, last_step=1000) == [
        Interval(0, 36),
        Interval(60, 84),
    ]


def test_runs_are_clipped_at_the_last_step() -> None:
    assert runs([96, 108], period=12, last_step=110) == [Interval(96, 110)]


def test_no_samples_no_intervals() -> None:
    assert runs([], period=12, last_step=100) == []


def test_short_gaps_are_merged_long_ones_kept() -> None:
    intervals = [Interval(0, 24), Interval(36, 48), Interval(200, 212)]
    assert merge_gaps(intervals, max_gap=24) == [Interval(0, 48), Interval(200, 212)]


def test_debounce_merges_first_then_drops_blips() -> None:
    # Two short pieces separated by a flicker gap survive as one; a lone blip does not.
    intervals = [Interval(0, 24), Interval(36, 60), Interval(300, 312)]
    assert debounce(intervals, max_gap=24, min_length=36) == [Interval(0, 60)]
