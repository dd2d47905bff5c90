"""load_experiments/1 over a dataset checks its event graphs' stamps, as KnowledgeBase.open
does: an events.ttl of another recording of the same episode names the right IRI and parses,
so only its stamp tells (tests/test_readers_agree.py's damage)."""

from __future__ import annotations

from pathlib import Path

import pytest
from every_command import EPISODE, sample_dataset
from test_readers_agree import another_recording

from vrdemo.dataset import DatasetError
from vrdemo.dataset.check import check_dataset
from vrdemo.kb import KnowledgeBase
from vrdemo.logic.errors import RuleError


@pytest.fixture
def damaged(tmp_path: Path) -> tuple[Path, str]:
    root = sample_dataset(tmp_path / "D")
    another_recording(root / EPISODE / "events.ttl")
    [problem] = check_dataset(root).problems
    return root, str(problem)


def test_the_method_refuses_an_event_graph_its_stamp_does_not_match(
    damaged: tuple[Path, str],
) -> None:
    root, said = damaged
    with pytest.raises(DatasetError) as caught:
        KnowledgeBase().load_experiments(root)
    assert str(caught.value) == said
    with pytest.raises(DatasetError) as caught:
        KnowledgeBase.open(root)
    assert str(caught.value) == said


def test_the_goal_refuses_it_too(damaged: tuple[Path, str]) -> None:
    root, said = damaged
    kb = KnowledgeBase()
    with pytest.raises((DatasetError, RuleError)) as caught:
        kb.ask(f"load_experiments('{root}')")
    assert said in str(caught.value)


def test_a_folder_of_event_graphs_is_not_a_dataset(tmp_path: Path) -> None:
    """Without dataset.json the files are loaded as they are (KnowRob's logs have no stamps)."""
    root = sample_dataset(tmp_path / "D")
    (root / "dataset.json").unlink()
    kb = KnowledgeBase()
    kb.load_experiments(root)
    assert len(kb.ask("rdf_has(E, rdf:type, knowrob:'RobotExperiment')")) == 2


def test_a_graph_changed_after_it_was_cached_is_checked_again(tmp_path: Path) -> None:
    """The cache holds the checked graphs; a graph changed since is parsed again, and
    checked before it is."""
    root = sample_dataset(tmp_path / "D")
    KnowledgeBase().load_experiments(root)  # parses, checks and caches every graph
    another_recording(root / EPISODE / "events.ttl")
    [problem] = check_dataset(root).problems
    with pytest.raises(DatasetError) as caught:
        KnowledgeBase().load_experiments(root)
    assert str(caught.value) == str(problem)


def test_a_cached_open_reads_no_meta_json(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """What the cache holds was checked when it was parsed: a cached open stats the graphs
    (the cache's own check) and reads no meta.json for them."""
    import vrdemo.kb.knowledge_base as knowledge_base

    root = sample_dataset(tmp_path / "D")
    KnowledgeBase().load_experiments(root)

    def no_reads(path: Path, version: int) -> None:
        raise AssertionError(f"read {path}")

    monkeypatch.setattr(knowledge_base, "check_version", no_reads)
    kb = KnowledgeBase()
    kb.load_experiments(root)
    assert kb.store.report is not None and kb.store.report.parsed == 0


def test_a_first_open_checks_each_event_graph_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """KnowledgeBase.open compares the stamps from the raw store's meta.json before any
    graph is parsed; the graphs it then parses are not checked again (a meta.json each)."""
    import vrdemo.kb.knowledge_base as knowledge_base

    root = sample_dataset(tmp_path / "D")
    read: list[Path] = []
    real = knowledge_base.check_version
    monkeypatch.setattr(
        knowledge_base,
        "check_version",
        lambda path, version: read.append(path) or real(path, version),
    )
    kb = KnowledgeBase.open(root)
    assert kb.store.report is not None and kb.store.report.parsed > 0
    assert read == []
