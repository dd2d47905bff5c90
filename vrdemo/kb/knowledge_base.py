"""The knowledge base: a rule program bound to event graphs and to a dataset's raw data.

    kb = KnowledgeBase.open("data/sample")
    kb.consult("rules/pancake.dl")
    kb.ask("pancake_success(Ep)")

It adds to the rule language:

- ``rdf_has(S, P, O)``, ``rdf_equal(A, B)``, ``rdfs_individual_of(I, C)``,
  ``rdfs_subclass_of(C, D)`` over the loaded graphs (vrdemo.kb.rdf);
- Allen relations between events, through ``knowrob:startTime``/``knowrob:endTime``;
- the computed predicates of vrdemo.kb.computed over the raw store (vrdemo.kb.raw);
- ``load_experiments(Path)`` and ``connect_to_db(Path)``, the paper's two set-up goals, also
  as the methods :meth:`KnowledgeBase.load_experiments` and :meth:`KnowledgeBase.connect_to_db`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np

from vrdemo.dataset import DatasetError, Episode
from vrdemo.dataset import vocabulary as vocab
from vrdemo.dataset.check import foreign_graph
from vrdemo.dataset.layout import EVENTS_FILE, INFO_FILE, META_FILE
from vrdemo.dataset.models import check_version, read_info
from vrdemo.dataset.stamps import check_episode_files, check_size
from vrdemo.dataset.vocabulary import expand
from vrdemo.kb.computed import Computed, one_at_a_time
from vrdemo.kb.explain import describe
from vrdemo.kb.raw import RawStore
from vrdemo.kb.rdf import RdfStore
from vrdemo.kb.relations import rdf_relations
from vrdemo.kb.vocabulary import RDF_TYPE
from vrdemo.logic import Answer, Program
from vrdemo.logic.errors import PrologError
from vrdemo.logic.explain import Explanation, explain
from vrdemo.logic.relation import Answers, Pattern, Relation
from vrdemo.logic.terms import IRI, String, Term, register_prefix
from vrdemo.ontology import ONTOLOGY_PATH

MODEL_NAME = IRI(expand(vocab.MODEL_NAME))
PARTICLE_COUNT = IRI(expand(vocab.PARTICLE_COUNT))
ROBOT_EXPERIMENT = IRI(expand(vocab.ROBOT_EXPERIMENT))


class KnowledgeBase:
    """Event graphs, raw data and rules, asked as one program."""

    def __init__(self) -> None:
        self.program = Program()
        self.rdf_paths: list[Path] = []
        self.store = RdfStore.of([], np.empty((0, 3), np.int32), aliases=False)
        self.raw_store: RawStore | None = None
        self.use_intervals_of_store()
        register_prefix("vrdemo", vocab.VRDEMO)
        register_prefix("vrlog", vocab.VRLOG)
        self.program.prefixes.update(vrdemo=vocab.VRDEMO, vrlog=vocab.VRLOG)
        self.install_rdf()
        self.install_computed()

    @classmethod
    def open(cls, dataset: str | Path) -> KnowledgeBase:
        """A knowledge base over a recorded dataset: its event graphs, the shipped ontology,
        and its raw data."""
        kb = cls()
        kb.connect_to_db(dataset)
        kb.load_experiments(dataset)
        kb.check_episode_graphs()
        return kb

    def check_event_files(self, dataset: Path) -> bool:
        """Every episode's events.ttl has the size its meta.json's stamp records, a ``stat``
        each before any is parsed (as ``vrdemo check`` compares it first), where the raw
        store of ``dataset`` has read the stamps already; otherwise each event graph is
        checked as it is about to be parsed (:func:`check_parsed_event_graphs`). An event
        graph of another recording of the same episode names the right IRI and would
        otherwise be answered from. Whether they were checked here."""
        raw = self.raw_store
        if raw is None or raw.root != dataset:
            return False
        check_episode_files(raw.episodes.values(), EVENTS_FILE)
        return True

    def check_episode_graphs(self) -> None:
        """Every episode's event graph types the episode's IRI (meta.json's) as a
        knowrob:RobotExperiment: an events.ttl copied from another episode would otherwise
        drop the episode from every answer that starts from its events."""
        experiments = set(self.store.subjects(RDF_TYPE, ROBOT_EXPERIMENT))
        for episode in self.raw().episodes.values():  # in scenario then id order
            if IRI(episode.iri) not in experiments:
                raise foreign_graph(episode.events, episode.iri)

    # -- set-up ---------------------------------------------------------------------------
    def load_experiments(self, path: str | Path) -> None:
        """Load every .ttl, .owl and .nt file under ``path`` (with the shipped ontology)."""
        path = Path(path)
        if not path.exists():
            raise DatasetError(path, "no such file or folder")
        checked = path if self.check_event_files(path) else None
        self.rdf_paths.append(path)
        first, *rest = self.rdf_paths
        self.store = RdfStore.open(
            first,
            extra=[*rest, ONTOLOGY_PATH],
            before_parse=partial(check_parsed_event_graphs, checked=checked),
        )
        for relation in self.rdf_relations:
            relation.use(self.store)
        self.use_intervals_of_store()
        self.program.changed()  # plans made over the old store's indexes are made again

    def use_intervals_of_store(self) -> None:
        """The Allen relations read the events' intervals from the current store (its table
        of intervals while that resolver is the program's)."""
        self.program.interval_resolver = self.store.interval_of
        self.program.interval_tables = (self.store.interval_of, self.store.interval_index)

    def connect_to_db(self, path: str | Path) -> None:
        """Use the raw data (Parquet frames and particles) of the dataset at ``path``."""
        self.raw_store = RawStore.open(path)

    def raw(self) -> RawStore:
        if self.raw_store is None:
            raise PrologError("existence error", "no raw data: connect_to_db/1 first")
        return self.raw_store

    # -- rules ----------------------------------------------------------------------------
    def consult(self, path: str | Path) -> None:
        self.program.consult(path)

    def ask(self, query: str, **budget: Any) -> list[Answer]:
        return self.program.ask(query, **budget)

    def solve(self, query: str, **budget: Any) -> Iterator[Answer]:
        return self.program.solve(query, **budget)

    def explain(self, query: str, **options: Any) -> Explanation:
        """Why a query holds (its proofs) or does not (where its clauses stopped), with the
        events and objects it names described (vrdemo.logic.explain; docs/studio.md)."""
        return explain(
            self.program, query, describe=lambda iri: describe(self.store, iri), **options
        )

    @property
    def episodes(self) -> dict[str, Episode]:
        """The dataset's episodes, by IRI."""
        return self.raw().episodes

    def episode(self, name: str, scenario: str | None = None) -> Episode:
        """The episode ``name`` denotes: its folder id (with ``scenario`` when ids repeat),
        ``pancake_000003``, the CURIE or the IRI an answer gives (vrdemo.dataset's resolver);
        an unknown name is an EpisodeNameError listing close matches."""
        return self.raw().dataset.episode(str.__str__(name), scenario)

    # -- RDF predicates --------------------------------------------------------------------
    def install_rdf(self) -> None:
        self.rdf_relations = rdf_relations(self.store)
        for relation in self.rdf_relations:
            self.program.register(relation.name, relation)
        self.program.register("load_experiments", SetUp("load_experiments", self.load_experiments))
        self.program.register("connect_to_db", SetUp("connect_to_db", self.connect_to_db))

    # -- computed predicates --------------------------------------------------------------
    def install_computed(self) -> None:
        computed = Computed(self.raw, self.model_names)
        for name, mode, names, batched in computed.predicates():
            self.program.register(name, one_at_a_time(batched), mode, names=names, batch=batched)

    def model_names(self, episode: Episode, model: Any) -> list[tuple[str, bool]]:
        """The raw-data names (and whether each is a particle group) that ``model`` denotes in
        an episode: a name, an individual of its event graph, or a class. The event graph
        names every model and group (``vrdemo:modelName``); groups carry their size
        (``vrdemo:particleCount``)."""
        store = self.store
        prefix = episode.iri + "_"
        named = IRI(prefix + str.__str__(model))
        if store.objects(named, MODEL_NAME):  # a name in the raw data
            individuals: tuple[Term, ...] = (named,)
        elif store.objects(model, MODEL_NAME):  # an individual
            individuals = (model,)
        else:  # a class
            individuals = store.individuals_of(model)
        found = []
        for individual in individuals:
            if not str.__str__(individual).startswith(prefix):
                continue
            is_group = bool(store.objects(individual, PARTICLE_COUNT))
            for name in store.objects(individual, MODEL_NAME):
                found.append((str.__str__(name), is_group))
        return found


def check_parsed_event_graphs(files: Sequence[Path], checked: Path | None = None) -> None:
    """Each events.ttl of a dataset's episode among ``files`` (about to be parsed) has the
    size its meta.json's stamp records, but those of the dataset ``checked`` (whose stamps
    the raw store compared already). A file the cache holds was checked when it was
    parsed, and is the same file since (its size, mtime and ctime unchanged): a cached open
    reads no meta.json for this."""
    versions: dict[Path, int] = {}
    for file in files:
        if file.name != EVENTS_FILE or len(file.parents) < 3:
            continue
        root = file.parents[2]  # <root>/scenario=<s>/episode=<id>/events.ttl
        if root == checked:
            continue
        if root not in versions:
            if not (root / INFO_FILE).is_file():
                continue  # event graphs laid out like a dataset's, not in one
            versions[root] = read_info(root / INFO_FILE).schema_version
        sizes = check_version(file.with_name(META_FILE), versions[root])
        check_size(file, (sizes or {}).get(EVENTS_FILE))


class SetUp(Relation):
    """``load_experiments(Path)`` and ``connect_to_db(Path)``: a goal that sets the knowledge
    base up (not a pure relation: evaluators run it where it is written, once per call)."""

    arity = 1
    argument_names = ("Path",)
    pure = False

    def __init__(self, name: str, action: Callable[[str], None]) -> None:
        self.name = name
        self.action = action

    def supports(self, pattern: Pattern) -> bool:
        return pattern == (True,)

    def unsupported(self, pattern: Pattern) -> PrologError:
        return PrologError("instantiation error", f"{self.indicator}: the path must be bound")

    def lookup(self, pattern: Pattern, key: tuple[Term, ...]) -> Answers:
        self.action(path_argument(key[0], self.indicator))
        return ((),)


def path_argument(term: Term, where: str) -> str:
    if type(term) not in (str, String):
        raise PrologError("type error", f"{where}: expected a path in quotes, found {term!r}")
    return str.__str__(term)
