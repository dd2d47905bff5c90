"""The columnar cache: reuse, invalidation, atomic rewrite; and errors that name the file."""

from __future__ import annotations

import gc
import json
import os
import shutil
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

from vrdemo.dataset import DatasetError
from vrdemo.dataset.atomic import temp_name
from vrdemo.kb.cache import CACHE_DIR, FORMAT_VERSION, MANIFEST, read_cache
from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.triples import COLUMN_NAMES
from vrdemo.kb.vocabulary import KNOWROB, RDF_TYPE
from vrdemo.logic.terms import IRI

KNOWROB_FIXTURES = Path(__file__).resolve().parents[1] / "fixtures" / "knowrob"
SUB_ACTION = IRI(KNOWROB + "subAction")


def episode_iri(index: int) -> IRI:
    return IRI(f"http://vrdemo.org/kb/log#pancake_{index:06d}")


def events_file(dataset: Path, index: int) -> Path:
    return dataset / "scenario=pancake" / f"episode={index:06d}" / "events.ttl"


@pytest.fixture
def dataset(tmp_path: Path, synthetic: ModuleType) -> Path:
    out = tmp_path / "data"
    synthetic.write_dataset(out, 4, seed=3)
    return out


def snapshot(store: RdfStore) -> list:
    return list(store.match())


def test_second_open_reuses_the_cache_and_gives_the_same_store(dataset: Path) -> None:
    first = RdfStore.open(dataset)
    assert first.report is not None
    assert (first.report.cache, first.report.parsed, first.report.files) == ("written", 5, 5)
    again = RdfStore.open(dataset)
    assert again.report is not None
    assert (again.report.cache, again.report.parsed, again.report.reused) == ("reused", 0, 5)
    assert snapshot(again) == snapshot(first)
    assert again.report.source_triples == first.report.source_triples
    uncached = RdfStore.open(dataset, cache=False)
    assert snapshot(uncached) == snapshot(first)


def test_an_added_episode_is_the_only_file_parsed(dataset: Path, synthetic: ModuleType) -> None:
    RdfStore.open(dataset)
    bigger = dataset.parent / "bigger"
    synthetic.write_dataset(bigger, 5, seed=3)
    shutil.copytree(events_file(bigger, 4).parent, events_file(dataset, 4).parent)
    store = RdfStore.open(dataset)
    assert store.report is not None
    assert (store.report.parsed, store.report.reused, store.report.cache) == (1, 5, "written")
    assert store.objects(episode_iri(4), SUB_ACTION)
    assert snapshot(store) == snapshot(RdfStore.open(dataset, cache=False))
    assert RdfStore.open(dataset).report.cache == "reused"  # type: ignore[union-attr]


def test_a_changed_file_is_parsed_again(dataset: Path) -> None:
    RdfStore.open(dataset)
    path = events_file(dataset, 1)
    text = path.read_text().replace('"make a pancake"', '"make two pancakes"')
    path.write_text(text)
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 1_000_000))
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.parsed == 1
    task = store.objects(episode_iri(1), IRI(KNOWROB + "taskContext"))
    assert task == ("make two pancakes",)
    assert snapshot(store) == snapshot(RdfStore.open(dataset, cache=False))


def test_a_touched_file_is_parsed_again(dataset: Path) -> None:
    RdfStore.open(dataset)
    path = events_file(dataset, 2)
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + 5_000_000))
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.parsed == 1


def test_an_edit_that_keeps_the_size_and_restores_the_mtime_is_parsed_again(
    dataset: Path,
) -> None:
    RdfStore.open(dataset)
    path = events_file(dataset, 3)
    stat = path.stat()
    text = path.read_text()
    edited = text.replace('"make a pancake"', '"make a crepe!!"')  # the same length
    assert edited != text and len(edited.encode()) == stat.st_size
    path.write_text(edited)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))  # what `touch -r` would put back
    assert (path.stat().st_size, path.stat().st_mtime_ns) == (stat.st_size, stat.st_mtime_ns)
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.parsed == 1
    task = store.objects(episode_iri(3), IRI(KNOWROB + "taskContext"))
    assert task == ("make a crepe!!",)


def test_a_removed_episode_leaves_the_store(dataset: Path) -> None:
    RdfStore.open(dataset)
    shutil.rmtree(events_file(dataset, 0).parent)
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.parsed == 0
    assert store.objects(episode_iri(0), SUB_ACTION) == ()
    assert snapshot(store) == snapshot(RdfStore.open(dataset, cache=False))


def test_leftover_temporary_folders_are_not_episodes(dataset: Path) -> None:
    partial = dataset / "scenario=pancake" / temp_name("episode=000009")
    partial.mkdir()
    (partial / "events.ttl").write_text("this is half an episode")
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.files == 5


@pytest.mark.parametrize("stray", ["episode=000009.vrdemo-tmp", "notes.ttl"])
def test_a_stray_entry_of_a_scenario_folder_is_an_error(dataset: Path, stray: str) -> None:
    # A Hive reader (DuckDB's scenario=*/episode=*) would take it for an episode.
    path = dataset / "scenario=pancake" / stray
    path.mkdir() if stray.startswith("episode=") else path.write_text("not an episode")
    with pytest.raises(DatasetError, match="not an episode folder") as caught:
        RdfStore.open(dataset)
    assert caught.value.path == path


def test_the_episode_files_are_never_written(dataset: Path) -> None:
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in dataset.rglob("*") if p.is_file()}
    RdfStore.open(dataset)
    os.utime(events_file(dataset, 3), ns=(1, 1))
    before[events_file(dataset, 3)] = (events_file(dataset, 3).read_bytes(), 1)
    RdfStore.open(dataset)
    after = {
        p: (p.read_bytes(), p.stat().st_mtime_ns)
        for p in dataset.rglob("*")
        if p.is_file() and CACHE_DIR not in p.parts
    }
    assert after == before


def test_the_cache_keeps_one_generation(dataset: Path) -> None:
    RdfStore.open(dataset)
    os.utime(events_file(dataset, 3), ns=(1, 1))
    RdfStore.open(dataset)
    names = sorted(
        p.name.split("-")[0] for p in (dataset / CACHE_DIR).iterdir() if p.name != ".lock"
    )
    assert names == ["arrays", MANIFEST, "terms"]


def test_a_damaged_cache_is_rebuilt(dataset: Path) -> None:
    expected = snapshot(RdfStore.open(dataset))
    for path in (dataset / CACHE_DIR).glob("arrays-*"):
        path.write_bytes(path.read_bytes()[:100])
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.cache == "written"
    assert snapshot(store) == expected
    (dataset / CACHE_DIR / MANIFEST).write_text("{not json")
    assert snapshot(RdfStore.open(dataset)) == expected


def test_folders_that_are_not_datasets_get_no_cache(tmp_path: Path) -> None:
    logs = tmp_path / "logs"
    shutil.copytree(KNOWROB_FIXTURES, logs)
    store = RdfStore.open(logs)
    assert store.report is not None and store.report.cache == "off: not a dataset"
    assert not (logs / CACHE_DIR).exists()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("@prefix : <http://x.org/#> .\n:a :b", "not valid Turtle"),
        ("", "empty file"),
        ('<http://x> <http://y> "unterminated .', "not valid Turtle"),
    ],
)
def test_a_corrupt_event_graph_is_an_error_naming_the_file(
    dataset: Path, text: str, expected: str
) -> None:
    RdfStore.open(dataset)  # a cache exists: the bad file is new to it
    bad = events_file(dataset, 2)
    bad.write_text(text)
    os.utime(bad, ns=(1, 1))
    with pytest.raises(DatasetError) as caught:
        RdfStore.open(dataset)
    assert caught.value.path == bad
    assert str(caught.value).startswith(f"{bad}: {expected}")


def test_a_missing_event_graph_is_an_error_naming_it(dataset: Path) -> None:
    events_file(dataset, 1).unlink()
    with pytest.raises(DatasetError, match="missing") as caught:
        RdfStore.open(dataset)
    assert caught.value.path == events_file(dataset, 1)


def test_corrupt_rdf_xml_is_an_error_naming_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "broken.owl"
    bad.write_text((KNOWROB_FIXTURES / "exp1.owl").read_text()[:900])
    with pytest.raises(DatasetError, match="not valid RDF/XML") as caught:
        RdfStore.open(tmp_path)
    assert caught.value.path == bad


def test_errors_in_parallel_parsing_name_the_file(tmp_path: Path, synthetic: ModuleType) -> None:
    dataset = tmp_path / "many"
    synthetic.write_dataset(dataset, 40, seed=1)
    bad = events_file(dataset, 33)
    bad.write_text("@prefix broken")
    with pytest.raises(DatasetError) as caught:
        RdfStore.open(dataset, jobs=2)
    assert caught.value.path == bad
    bad.unlink()
    shutil.rmtree(bad.parent)
    parallel = RdfStore.open(dataset, jobs=2, cache=False)
    assert snapshot(parallel) == snapshot(RdfStore.open(dataset, jobs=1, cache=False))


def test_a_missing_path_is_an_error(tmp_path: Path) -> None:
    with pytest.raises(DatasetError, match="no such file"):
        RdfStore.open(tmp_path / "nowhere")


def test_an_event_graph_that_is_not_text_is_an_error_naming_it(dataset: Path) -> None:
    bad = events_file(dataset, 0)
    bad.write_bytes(b"\xff\xfe\x00garbage\x00" * 10)
    with pytest.raises(DatasetError, match="not valid Turtle") as caught:
        RdfStore.open(dataset)
    assert caught.value.path == bad


def columns_of(store: RdfStore) -> dict[str, list]:
    return {name: getattr(store._columns, name).tolist() for name in COLUMN_NAMES}


def test_the_cache_keeps_the_arranged_store(dataset: Path) -> None:
    """The columns a cached open reads (sorted rows, per-predicate orders, distinct counts)
    are those the first open arranged, over the same terms, and answer alike."""
    first = RdfStore.open(dataset)
    again = RdfStore.open(dataset)
    assert again.report is not None and again.report.cache == "reused"
    assert columns_of(again) == columns_of(first)
    assert again._terms == first._terms
    rebuilt = RdfStore.of(first._terms, read_cache(dataset / CACHE_DIR).triples)  # type: ignore[union-attr]
    assert columns_of(rebuilt) != {} and snapshot(rebuilt) == snapshot(again)
    for p in again.predicates():
        assert again.subject_table(p) == first.subject_table(p)
        assert again.object_index(p) == first.object_index(p)
        assert again.distinct(p) == first.distinct(p)


def rewrite_manifest(dataset: Path, change: Callable[[dict], None]) -> None:
    path = dataset / CACHE_DIR / MANIFEST
    manifest = json.loads(path.read_text())
    change(manifest)
    path.write_text(json.dumps(manifest))


def test_a_cache_of_an_older_format_is_rebuilt(dataset: Path) -> None:
    expected = snapshot(RdfStore.open(dataset))
    rewrite_manifest(dataset, lambda m: m.update(version=FORMAT_VERSION - 1))
    store = RdfStore.open(dataset)
    assert store.report is not None
    assert (store.report.cache, store.report.parsed) == ("written", store.report.files)
    assert snapshot(store) == expected
    assert json.loads((dataset / CACHE_DIR / MANIFEST).read_text())["version"] == FORMAT_VERSION


def test_other_alias_tables_rebuild_the_store_not_the_triples(dataset: Path) -> None:
    expected = snapshot(RdfStore.open(dataset))
    rewrite_manifest(dataset, lambda m: m["store"].update(aliases="another release"))
    store = RdfStore.open(dataset)
    assert store.report is not None
    assert (store.report.cache, store.report.parsed) == ("written", 0)
    assert snapshot(store) == expected
    assert RdfStore.open(dataset).report.cache == "reused"  # type: ignore[union-attr]


def test_the_cached_store_has_the_alias_twins_and_their_new_iris(dataset: Path) -> None:
    """An extra file with knowrob:Timepoint individuals: their twins typed knowrob:TimePoint,
    an IRI no file names (an id after the table's), come from the cache."""
    log = KNOWROB_FIXTURES / "1d08d2a80-b711-11eb-aa6a-eba4eb72d71d_ED.owl"
    first = RdfStore.open(dataset, extra=[log])
    manifest = json.loads((dataset / CACHE_DIR / MANIFEST).read_text())
    assert manifest["store"]["added_iris"] == [KNOWROB + "TimePoint"]
    again = RdfStore.open(dataset, extra=[log])
    assert again.report is not None and again.report.cache == "reused"
    uncached = RdfStore.open(dataset, extra=[log], cache=False)
    assert snapshot(again) == snapshot(first) == snapshot(uncached)
    timepoints = again.subjects(RDF_TYPE, IRI(KNOWROB + "Timepoint"))
    assert timepoints and set(timepoints) <= set(
        again.subjects(RDF_TYPE, IRI(KNOWROB + "TimePoint"))
    )


def test_a_store_without_aliases_is_made_not_kept(dataset: Path) -> None:
    RdfStore.open(dataset)
    plain = RdfStore.open(dataset, aliases=False)
    assert plain.report is not None and plain.report.cache == "reused"
    assert snapshot(plain) == snapshot(RdfStore.open(dataset, cache=False, aliases=False))
    assert json.loads((dataset / CACHE_DIR / MANIFEST).read_text())["store"] is not None


@pytest.mark.parametrize("damage", ["short", "out of range"])
def test_damaged_store_columns_are_not_answered_from(dataset: Path, damage: str) -> None:
    expected = snapshot(RdfStore.open(dataset))
    [path] = (dataset / CACHE_DIR).glob("arrays-*")
    with np.load(path) as stored:
        arrays = dict(stored)
    if damage == "short":
        arrays["store_by_subject"] = arrays["store_by_subject"][:-1]
    else:
        arrays["store_o"] = arrays["store_o"] + 10**6
    with open(path, "wb") as sink:
        np.savez(sink, **arrays)
    store = RdfStore.open(dataset)
    assert store.report is not None and store.report.cache == "written"
    assert snapshot(store) == expected


@pytest.mark.parametrize("enabled", [True, False])
def test_an_open_leaves_the_collector_as_it_was(dataset: Path, enabled: bool) -> None:
    """The open pauses Python's cyclic collector (its objects hold no cycles) and puts it
    back as it found it, on a cached open, a first one, and one that fails."""
    was = gc.isenabled()
    try:
        (gc.enable if enabled else gc.disable)()
        RdfStore.open(dataset)
        assert gc.isenabled() is enabled
        RdfStore.open(dataset)
        assert gc.isenabled() is enabled
        events_file(dataset, 2).write_text("@prefix : <http://x.org/#> .\n:a :b")
        with pytest.raises(DatasetError):
            RdfStore.open(dataset)
        assert gc.isenabled() is enabled
    finally:
        (gc.enable if was else gc.disable)()


ONTOLOGY = """\
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix x: <http://x.org/onto#> .
x:Cup a owl:Class ; rdfs:subClassOf x:Container .
"""


def install(tmp_path: Path, name: str, text: str = ONTOLOGY) -> Path:
    """An ontology file as another install (another worktree) would hold it."""
    path = tmp_path / name / "ontology.ttl"
    path.parent.mkdir()
    path.write_text(text)
    return path


def test_the_same_ontology_from_another_path_reuses_the_cache(
    dataset: Path, tmp_path: Path
) -> None:
    first = RdfStore.open(dataset, extra=[install(tmp_path, "one")])
    assert first.report is not None and first.report.cache == "written"
    for name in ("two", "three"):  # other paths, other times, the same content
        again = RdfStore.open(dataset, extra=[install(tmp_path, name)])
        assert again.report is not None
        assert (again.report.cache, again.report.parsed) == ("reused", 0)
        assert snapshot(again) == snapshot(first)
    back = RdfStore.open(dataset, extra=[tmp_path / "one" / "ontology.ttl"])
    assert back.report is not None and back.report.cache == "reused"  # and for the first path


def test_a_changed_ontology_is_parsed_again_even_with_its_size_and_times(
    dataset: Path, tmp_path: Path
) -> None:
    path = install(tmp_path, "one")
    RdfStore.open(dataset, extra=[path])
    stat = path.stat()
    changed = ONTOLOGY.replace("x:Container", "x:Containex")  # the same size
    path.write_text(changed)
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns))
    assert path.stat().st_size == stat.st_size
    for ontology in (path, install(tmp_path, "two", changed)):
        store = RdfStore.open(dataset, extra=[ontology])
        assert store.report is not None
        assert store.report.parsed == (1 if ontology == path else 0)
        cup = IRI("http://x.org/onto#Cup")
        assert IRI("http://x.org/onto#Containex") in store.superclasses(cup)
        assert IRI("http://x.org/onto#Container") not in store.superclasses(cup)
        assert snapshot(store) == snapshot(RdfStore.open(dataset, extra=[ontology], cache=False))


@pytest.mark.parametrize(
    "line",
    ['x:Cup rdfs:comment [ rdfs:label "a blank node" ] .', "x:Cup rdfs:seeAlso <notes.ttl> ."],
)
def test_an_ontology_whose_triples_depend_on_its_path_is_parsed_at_another(
    dataset: Path, tmp_path: Path, line: str
) -> None:
    """A blank node is named after its file's path, a relative IRI resolved against it: at
    another path the same text gives other triples, so the cache holds it for its path only."""
    text = ONTOLOGY + line + "\n"
    one, two = install(tmp_path, "one", text), install(tmp_path, "two", text)
    RdfStore.open(dataset, extra=[one])
    assert RdfStore.open(dataset, extra=[one]).report.cache == "reused"  # type: ignore[union-attr]
    moved = RdfStore.open(dataset, extra=[two])
    assert moved.report is not None and moved.report.parsed == 1
    assert snapshot(moved) == snapshot(RdfStore.open(dataset, extra=[two], cache=False))
    assert snapshot(moved) != snapshot(RdfStore.open(dataset, extra=[one], cache=False))


def test_a_cache_that_knows_the_ontology_by_its_path_parses_only_the_ontology(
    dataset: Path, tmp_path: Path
) -> None:
    """A cache written before files outside the dataset were known by content (no ``sha256``
    in its manifest): its episodes are reused, the ontology parsed once more."""
    path = install(tmp_path, "one")
    RdfStore.open(dataset, extra=[path])
    manifest_path = dataset / CACHE_DIR / MANIFEST
    manifest = json.loads(manifest_path.read_text())
    for entry in manifest["files"]:
        entry.pop("sha256", None)
        entry.pop("anywhere", None)
    manifest_path.write_text(json.dumps(manifest))
    store = RdfStore.open(dataset, extra=[path])
    assert store.report is not None
    assert (store.report.parsed, store.report.reused, store.report.cache) == (1, 5, "written")
    assert RdfStore.open(dataset, extra=[install(tmp_path, "two")]).report.cache == "reused"  # type: ignore[union-attr]


def test_the_shipped_ontology_from_another_install_reuses_the_cache(
    dataset: Path, tmp_path: Path
) -> None:
    """Two worktrees (two installs) open one dataset: the shipped ontology's triples do not
    depend on its path, so the second reuses what the first cached."""
    from vrdemo.ontology import ONTOLOGY_PATH

    RdfStore.open(dataset, extra=[ONTOLOGY_PATH])
    other = install(tmp_path, "other", ONTOLOGY_PATH.read_text())
    store = RdfStore.open(dataset, extra=[other])
    assert store.report is not None
    assert (store.report.cache, store.report.parsed) == ("reused", 0)


@pytest.fixture
def reads(monkeypatch: pytest.MonkeyPatch) -> list[Path]:
    """The arrays files whose source triples were read (vrdemo.kb.cache reads them lazily)."""
    from vrdemo.kb import cache

    read: list[Path] = []
    reader = cache._triples_reader

    def counted(path: Path, rows: int, term_count: int) -> Callable[[], np.ndarray]:
        read_them = reader(path, rows, term_count)

        def read_now() -> np.ndarray:
            read.append(path)
            return read_them()

        return read_now

    monkeypatch.setattr(cache, "_triples_reader", counted)
    return read


def test_an_open_from_the_cached_store_reads_no_source_triples(
    dataset: Path, reads: list[Path]
) -> None:
    first = RdfStore.open(dataset)
    again = RdfStore.open(dataset)
    assert again.report is not None and again.report.cache == "reused"
    assert reads == []
    assert again.report.source_triples == first.report.source_triples  # type: ignore[union-attr]
    # a store without the alias tables is made of them, so it reads them
    plain = RdfStore.open(dataset, aliases=False)
    assert len(reads) == 1 and plain.report is not None and plain.report.cache == "reused"
    assert snapshot(plain) == snapshot(RdfStore.open(dataset, aliases=False, cache=False))


def test_source_triples_gone_or_damaged_after_the_manifest_was_read_are_parsed_again(
    dataset: Path, reads: list[Path]
) -> None:
    """Read lazily, a generation's arrays may be gone (another writer replaced it) or not fit
    the manifest: then the cache is not used, every file is parsed, nothing is lost."""
    expected = snapshot(RdfStore.open(dataset))
    cached = read_cache(dataset / CACHE_DIR)
    assert cached is not None and cached.with_triples() is not None
    for path in (dataset / CACHE_DIR).glob("arrays-*"):
        path.unlink()
    assert cached.with_triples() is None
    RdfStore.open(dataset)
    rewrite_manifest(dataset, lambda m: m["files"][0].update(triples=m["files"][0]["triples"] + 1))
    os.utime(events_file(dataset, 2), ns=(1, 1))  # a file to parse: the triples are read
    store = RdfStore.open(dataset)
    assert store.report is not None
    assert (store.report.cache, store.report.parsed) == ("written", store.report.files)
    assert snapshot(store) == expected
