"""Values from rules and datasets reach DuckDB only as bound parameters
(docs/knowledge-base.md).

A dataset whose models, links and particle groups are named by SQL-injection attempts (the
names a rule's model or class resolves to in the event graph go into the SQL; a rule's link
goes in as written): each query answers exactly that name's rows (no more, no fewer), and
nothing else happens (no file written, no table dropped). The same attempts as episodes and
as names the dataset does not have are clean existence errors or empty answers. File paths
are bound too, and a dataset folder whose name holds glob wildcards reads its own files.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hand_made import every_step, write_actions, write_info, write_meta
from rdflib import RDF, Graph, Literal, Namespace, URIRef

from vrdemo.kb import KnowledgeBase
from vrdemo.logic import RuleError
from vrdemo.logic.writer import quote_atom

PWNED = Path("/tmp/vrdemo-injection-pwned")
ATTEMPTS = [
    "x' OR '1'='1",
    "x' OR 1=1 --",
    'x" OR ""="',
    "'; DROP TABLE requests; --",
    "'); DROP TABLE requests; --",
    f"'; COPY (SELECT 1) TO '{PWNED}.csv'; --",
    f"'; ATTACH '{PWNED}.db'; --",
    "'; INSTALL httpfs; LOAD httpfs; --",
    "'; PRAGMA database_list; --",
    "'; SELECT * FROM read_csv('/etc/passwd'); --",
    "' UNION SELECT 1, 2, 3, 4, 5, 6, 7, 8 --",
    "' || (SELECT version()) || '",
    "base' AND p.model = 'spatula",
    "1; SELECT 1",
    "$files",
    "${files}",
    "$1",
    "?",
    ":name",
    "%",
    "*",
    "**/*.parquet",
    "/* */",
    "--",
    "\\'",
    "'",
    '"',
    "getenv('HOME')",
    "requests",
    "p.model",
    "../../etc/passwd",
    "file:///etc/passwd",
    "s3://bucket/frames.parquet",
    "é 🍳 ﬀ",
]
VRLOG = Namespace("http://vrdemo.org/kb/log#")
VRDEMO = Namespace("http://vrdemo.org/kb/vrdemo.owl#")
KNOWROB = Namespace("http://knowrob.org/kb/knowrob.owl#")
IRI = str(VRLOG["pancake_000000"])


def write_hostile_episode(root: Path) -> None:
    """One episode: a model per attempt (at x = its index), a hand whose links are named by
    the attempts (at y = the index), a particle group per attempt (index + 1 particles)."""
    folder = root / "scenario=pancake" / "episode=000000"
    folder.mkdir(parents=True)
    steps = np.array([0, 1], np.int32)
    models = ATTEMPTS + ["hand"] * len(ATTEMPTS)
    links = ["base"] * len(ATTEMPTS) + ATTEMPTS
    n = len(models)
    frames = {
        "step": np.repeat(steps, n),
        "t": np.repeat(steps.astype(np.float64), n),
        "model": pa.array(models * 2).dictionary_encode(),
        "link": pa.array(links * 2).dictionary_encode(),
        "x": np.tile([float(i) for i in range(len(ATTEMPTS))] + [0.0] * len(ATTEMPTS), 2),
        "y": np.tile([0.0] * len(ATTEMPTS) + [float(i) for i in range(len(ATTEMPTS))], 2),
    }
    frames |= {c: np.zeros(2 * n) for c in ("z", "qx", "qy", "qz")} | {"qw": np.ones(2 * n)}
    frames |= {f"aabb_{e}_{a}": np.zeros(2 * n) for e in ("min", "max") for a in "xyz"}
    pq.write_table(pa.table(frames), folder / "frames.parquet")
    groups = [g for i, g in enumerate(ATTEMPTS) for _ in range(i + 1)]
    ids = [k for i in range(len(ATTEMPTS)) for k in range(i + 1)]
    particles = {
        "step": np.repeat(steps, len(groups)),
        "t": np.repeat(steps.astype(np.float64), len(groups)),
        "group": pa.array(groups * 2).dictionary_encode(),
        "particle": np.array(ids * 2, np.int32),
    }
    particles |= {c: np.zeros(2 * len(groups)) for c in ("x", "y", "z", "qx", "qy", "qz")}
    particles |= {"qw": np.ones(2 * len(groups))}
    pq.write_table(pa.table(particles), folder / "particles.parquet")
    graph = Graph()
    episode = URIRef(IRI)
    graph.add((episode, RDF.type, KNOWROB.RobotExperiment))
    for i, name in enumerate(ATTEMPTS):
        for kind, count in (("Model", None), ("Group", i + 1)):
            individual = URIRef(f"{IRI}_{kind.lower()}{i}")
            graph.add((individual, RDF.type, KNOWROB[f"{kind}{i}"]))
            graph.add((individual, VRDEMO.modelName, Literal(name)))
            if count is not None:
                graph.add((individual, VRDEMO.particleCount, Literal(count)))
    hand = URIRef(f"{IRI}_hand")
    graph.add((hand, VRDEMO.modelName, Literal("hand")))
    graph.serialize(folder / "events.ttl", format="turtle")
    write_actions(folder, steps)
    counts = {name: i + 1 for i, name in enumerate(ATTEMPTS)}
    write_meta(
        folder,
        "pancake",
        "000000",
        models=dict.fromkeys([*ATTEMPTS, "hand"], "knowrob:Artifact"),
        particle_groups={g: {"class": "knowrob:Dough", "count": c} for g, c in counts.items()},
        **every_step(1),
    )
    write_info(root, ["pancake"])


@pytest.fixture(scope="module")
def kb(tmp_path_factory: pytest.TempPathFactory) -> KnowledgeBase:
    root = tmp_path_factory.mktemp("injection") / "data"
    write_hostile_episode(root)
    return KnowledgeBase.open(root)


def atom(name: str) -> str:
    return quote_atom(name)


def model(index: int) -> str:
    """The rule's name for the model called ATTEMPTS[index]: its class."""
    return f"knowrob:'Model{index}'"


def group(index: int) -> str:
    return f"knowrob:'Group{index}'"


@pytest.mark.parametrize("index", range(len(ATTEMPTS)), ids=ATTEMPTS)
def test_a_hostile_model_name_reads_only_that_model(kb: KnowledgeBase, index: int) -> None:
    [answer] = kb.ask(f"pose_at('{IRI}', {model(index)}, 1, P)")
    assert answer["P"][:2] == [float(index), 0.0]
    [path] = kb.ask(f"trajectory('{IRI}', {model(index)}, 0, 1, P)")
    assert [point[1] for point in path["P"]] == [float(index)] * 2


@pytest.mark.parametrize("index", range(len(ATTEMPTS)), ids=ATTEMPTS)
def test_a_hostile_link_name_reads_only_that_link(kb: KnowledgeBase, index: int) -> None:
    [answer] = kb.ask(f"link_trajectory('{IRI}', hand, {atom(ATTEMPTS[index])}, 0, 1, P)")
    assert [point[2] for point in answer["P"]] == [float(index)] * 2


@pytest.mark.parametrize("index", range(len(ATTEMPTS)), ids=ATTEMPTS)
def test_a_hostile_group_name_counts_only_that_group(kb: KnowledgeBase, index: int) -> None:
    [answer] = kb.ask(f"particle_count('{IRI}', {group(index)}, 1, N)")
    assert answer["N"] == index + 1


@pytest.mark.parametrize("attempt", ATTEMPTS)
def test_a_hostile_episode_or_unknown_name_is_an_existence_error(
    kb: KnowledgeBase, attempt: str
) -> None:
    with pytest.raises(RuleError, match="existence error: pose_at/4: no episode"):
        kb.ask(f"pose_at({atom(attempt)}, hand, 1, P)")
    with pytest.raises(
        RuleError, match="existence error: pose_at/4: episode pancake_000000 has no model"
    ):
        kb.ask(f"pose_at('{IRI}', {atom(attempt + ' not here')}, 1, P)")
    assert kb.ask(f"link_trajectory('{IRI}', hand, {atom(attempt + ' no link')}, 0, 1, P)") == [
        {"P": []}
    ]


def test_nothing_happened_beside_the_answers(kb: KnowledgeBase) -> None:
    for suffix in (".csv", ".db"):
        assert not Path(f"{PWNED}{suffix}").exists()
    assert kb.ask(f"particle_count('{IRI}', {group(0)}, 1, N)") == [{"N": 1}]


def test_a_dataset_folder_named_like_a_glob_reads_its_own_files(tmp_path: Path) -> None:
    mine = tmp_path / "d[12]"
    write_hostile_episode(mine)
    other = tmp_path / "d1"  # what the folder's name matches as a glob pattern
    shutil.copytree(mine, other)
    frames = other / "scenario=pancake" / "episode=000000" / "frames.parquet"
    table = pq.read_table(frames)
    pq.write_table(table.set_column(4, "x", pa.array(np.full(len(table), 99.0))), frames)
    for root, x in ((mine, 0.0), (other, 99.0), (tmp_path / "d*", 0.0)):
        if root.name == "d*":
            shutil.copytree(mine, root)
        [answer] = KnowledgeBase.open(root).ask(f"pose_at('{IRI}', {model(0)}, 1, P)")
        assert answer["P"][0] == x, root
