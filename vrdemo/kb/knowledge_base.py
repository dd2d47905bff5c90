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

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from vrdemo.kb.computed import Computed, one_at_a_time
from vrdemo.kb.errors import DatasetError
from vrdemo.kb.raw import Episode, RawStore
from vrdemo.kb.rdf import RdfStore
from vrdemo.logic import Answer, Program
from vrdemo.logic.database import NONDET
from vrdemo.logic.errors import PrologError
from vrdemo.logic.terms import IRI, NAME_TYPES, String, Term, Var, deref, register_prefix
from vrdemo.logic.unify import undo, unify
from vrdemo.ontology import ONTOLOGY_PATH

VRDEMO = "http://vrdemo.org/kb/vrdemo.owl#"
VRLOG = "http://vrdemo.org/kb/log#"
MODEL_NAME = IRI(VRDEMO + "modelName")
PARTICLE_COUNT = IRI(VRDEMO + "particleCount")


class KnowledgeBase:
    """Event graphs, raw data and rules, asked as one program."""

    def __init__(self) -> None:
        self.program = Program()
        self.rdf_paths: list[Path] = []
        self.store = RdfStore([], np.empty((0, 3), np.int32), aliases=False)
        self.raw_store: RawStore | None = None
        self.program.interval_resolver = lambda event: self.store.interval_of(event)
        register_prefix("vrdemo", VRDEMO)
        register_prefix("vrlog", VRLOG)
        self.program.prefixes.update(vrdemo=VRDEMO, vrlog=VRLOG)
        self.install_rdf()
        self.install_computed()

    @classmethod
    def open(cls, dataset: str | Path) -> KnowledgeBase:
        """A knowledge base over a recorded dataset: its event graphs, the shipped ontology,
        and its raw data."""
        kb = cls()
        kb.connect_to_db(dataset)
        kb.load_experiments(dataset)
        return kb

    # -- set-up ---------------------------------------------------------------------------
    def load_experiments(self, path: str | Path) -> None:
        """Load every .ttl, .owl and .nt file under ``path`` (with the shipped ontology)."""
        path = Path(path)
        if not path.exists():
            raise DatasetError(path, "no such file or folder")
        self.rdf_paths.append(path)
        first, *rest = self.rdf_paths
        self.store = RdfStore.open(first, extra=[*rest, ONTOLOGY_PATH])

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

    @property
    def episodes(self) -> dict[str, Episode]:
        return self.raw().episodes

    # -- RDF built-ins --------------------------------------------------------------------
    def install_rdf(self) -> None:
        for name, arity, function in (
            ("rdf_has", 3, self.rdf_has),
            ("rdf_equal", 2, self.rdf_equal),
            ("rdfs_individual_of", 2, self.rdfs_individual_of),
            ("rdfs_subclass_of", 2, self.rdfs_subclass_of),
            ("load_experiments", 1, self.load_experiments_goal),
            ("connect_to_db", 1, self.connect_to_db_goal),
        ):
            self.program.define_builtin(name, arity, NONDET, function)

    def rdf_has(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        s, p, o = deref(goal[1]), deref(goal[2]), deref(goal[3])
        store = self.store
        if type(p) is not Var:
            if type(s) is not Var:
                yield from bind_each(o, store.objects(s, p), trail)
            elif type(o) is not Var:
                yield from bind_each(s, store.subjects(p, o), trail)
            else:
                yield from bind_pairs(s, o, store.pairs(p), trail)
            return
        for triple in store.match(
            None if type(s) is Var else s, None, None if type(o) is Var else o
        ):
            mark = len(trail)
            if (
                unify(goal[1], triple[0], trail)
                and unify(p, triple[1], trail)
                and unify(goal[3], triple[2], trail)
            ):
                yield True
            undo(trail, mark)

    def rdf_equal(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        a, b = deref(goal[1]), deref(goal[2])
        if type(a) is Var and type(b) is Var:
            raise PrologError("instantiation error", "rdf_equal/2: one side must be bound")
        if type(a) is Var:
            a, b = b, a
        yield from bind_each(b, self.store.same_as(a), trail)

    def rdfs_individual_of(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        store = self.store
        return by_mode(goal, store.classes_of, store.individuals_of, store.individual_pairs, trail)

    def rdfs_subclass_of(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        store = self.store
        return by_mode(goal, store.superclasses, store.subclasses, store.subclass_pairs, trail)

    def load_experiments_goal(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        self.load_experiments(path_argument(goal[1], "load_experiments/1"))
        yield True

    def connect_to_db_goal(self, goal: Any, trail: list[Var]) -> Iterator[bool]:
        self.connect_to_db(path_argument(goal[1], "connect_to_db/1"))
        yield True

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


def bind_each(var: Term, values: tuple[Term, ...], trail: list[Var]) -> Iterator[bool]:
    """Unify ``var`` with each value in turn (a bound ``var`` is a membership test)."""
    if type(var) is not Var:
        if any(same_constant(value, var) for value in values):
            yield True
        return
    for value in values:
        var.ref = value
        trail.append(var)
        yield True


def same_constant(a: Term, b: Term) -> bool:
    """Equal as the engine's unification sees constants (an IRI equals its atom)."""
    if a != b:
        return False
    return type(a) is type(b) or (type(a) in NAME_TYPES and type(b) in NAME_TYPES)


def by_mode(
    goal: Any,
    forward: Callable[[Term], tuple[Term, ...]],
    backward: Callable[[Term], tuple[Term, ...]],
    pairs: Callable[[], tuple[tuple[Term, Term], ...]],
    trail: list[Var],
) -> Iterator[bool]:
    """A relation R(A, B) answered by the store's look-up for whichever side is bound:
    ``forward(a)`` gives the Bs of a bound A, ``backward(b)`` the As of a bound B, ``pairs()``
    all (A, B) when neither is."""
    a, b = deref(goal[1]), deref(goal[2])
    if type(a) is not Var:
        return bind_each(b, forward(a), trail)
    if type(b) is not Var:
        return bind_each(a, backward(b), trail)
    return bind_pairs(a, b, pairs(), trail)


def bind_pairs(
    a: Term, b: Term, pairs: tuple[tuple[Term, Term], ...], trail: list[Var]
) -> Iterator[bool]:
    for x, y in pairs:
        mark = len(trail)
        if unify(a, x, trail) and unify(b, y, trail):
            yield True
        undo(trail, mark)


def path_argument(term: Term, where: str) -> str:
    term = deref(term)
    if type(term) is Var:
        raise PrologError("instantiation error", f"{where}: the path must be bound")
    if type(term) not in (str, String):
        raise PrologError("type error", f"{where}: expected a path in quotes, found {term!r}")
    return str.__str__(term)
