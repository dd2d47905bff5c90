"""The recorder: drives a demonstrator in a world and writes what happens (docs/dataset.md,
docs/events.md).

`record_dataset` records many episodes into a dataset folder; `run_demonstration` and
`write_episode` are the two halves of one episode (physics with logging and detection,
then the atomic write of frames, particles, event graph and meta.json).
"""

from vrdemo.record.dataset import (
    DatasetError,
    EpisodeResult,
    episode_id,
    episode_seed,
    record_dataset,
    record_one,
)
from vrdemo.record.episode import RecordSettings, run_bare, run_demonstration, write_episode
from vrdemo.record.scenarios import Scenario, TaskScenario, UnknownScenario, task_scenario
from vrdemo.record.thresholds import DEFAULT_THRESHOLDS, Thresholds

__all__ = [
    "DEFAULT_THRESHOLDS",
    "DatasetError",
    "EpisodeResult",
    "RecordSettings",
    "Scenario",
    "TaskScenario",
    "Thresholds",
    "UnknownScenario",
    "episode_id",
    "episode_seed",
    "record_dataset",
    "record_one",
    "run_bare",
    "run_demonstration",
    "task_scenario",
    "write_episode",
]
