"""Same seed, same episode across machines, and the limit of it (docs/reproducibility.md).

- An episode recorded elsewhere (tests/fixtures/reproducibility/elsewhere.json: another CPU,
  emulated, with other numpy and BLAS kernels) is recorded again here, the same float64
  physics state after every step, the same tables, events and outcome.
- The BLAS kernels numpy loads for the CPU do not reach the episode (they once did: the
  AVX-512 kernel of a dot product made data/sample's episodes).
- The limit: the C math library. Its other variant (glibc's, for CPUs without FMA) changes
  the episode, and the `libm` fact in meta.json tells the two apart.
- Why a replay carries no state snapshots: PyBullet's restore does not continue the run.
"""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from short_episode import BASE_SEED, CASES, first_difference, record_short

from vrdemo.record import TaskScenario, episode_seed
from vrdemo.record.machine import REQUIRED, differences, machine_facts
from vrdemo.sim.bullet import pb
from vrdemo.sim.digest import state_digest

FIXTURE = Path(__file__).parents[1] / "fixtures" / "reproducibility" / "elsewhere.json"
HERE = Path(__file__).parent


def _record_in_subprocess(task: str, out: Path, env: dict[str, str]) -> dict[str, Any]:
    """record_short in a fresh Python with `env` added (read when numpy and libc load)."""
    script = (
        "import json, sys\n"
        f"sys.path.insert(0, {str(HERE)!r})\n"
        "from pathlib import Path\n"
        "from short_episode import record_short\n"
        f"(Path({str(out)!r}) / 'scenario={task}').mkdir(parents=True)\n"
        f"print(json.dumps(record_short({task!r}, {CASES[task]}, Path({str(out)!r}))))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", script],
        env={**os.environ, **env},
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(done.stdout.splitlines()[-1])


@pytest.fixture(scope="module")
def here(tmp_path_factory: pytest.TempPathFactory) -> Callable[[str], dict[str, Any]]:
    """The short episode of a task recorded in this process (once per task)."""
    runs: dict[str, dict[str, Any]] = {}

    def run(task: str) -> dict[str, Any]:
        if task not in runs:
            out = tmp_path_factory.mktemp(task)
            (out / f"scenario={task}").mkdir()
            runs[task] = record_short(task, CASES[task], out)
        return runs[task]

    return run


def _assert_same_run(ours: dict[str, Any], theirs: dict[str, Any], where: str) -> None:
    step = first_difference(ours["state"], theirs["state"])
    assert step is None, f"the physics state here differs from {where} from step {step} on"
    assert ours["tables"] == theirs["tables"]
    assert ours["events"] == theirs["events"]
    assert ours["outcome"] == theirs["outcome"]


@pytest.mark.parametrize("task", sorted(CASES))
def test_an_episode_recorded_elsewhere_is_recorded_again_here_step_for_step(
    task: str, here: Callable[[str], dict[str, Any]]
) -> None:
    fixture = json.loads(FIXTURE.read_text(encoding="utf-8"))
    if unlike := differences(fixture["platform"]):
        pytest.skip(
            "the fixture's machine differs from this one in facts the physics depends on "
            f"({'; '.join(unlike)}): docs/reproducibility.md"
        )
    _assert_same_run(here(task), fixture["cases"][task], f"{fixture['recorded_on']}")


def _dot_in_subprocess(env: dict[str, str]) -> float:
    """A dot product that OpenBLAS's Haswell and Prescott kernels round differently."""
    code = "import numpy as np; print(float(np.array([1e16, 1.0, -1e16, 1.0]) @ np.ones(4)))"
    done = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, **env}, capture_output=True, text=True
    )
    return float(done.stdout)


@pytest.mark.skipif(platform.machine() != "x86_64", reason="OpenBLAS's Prescott kernels are x86")
def test_the_blas_kernels_numpy_loads_do_not_reach_the_episode(
    here: Callable[[str], dict[str, Any]], tmp_path: Path
) -> None:
    other = {"OPENBLAS_CORETYPE": "Prescott", "NPY_DISABLE_CPU_FEATURES": "X86_V3"}
    if "openblas" not in json.dumps(np.show_config(mode="dicts")).lower():
        pytest.skip("numpy is not built with OpenBLAS here: no kernels to swap")
    if _dot_in_subprocess(other) == _dot_in_subprocess({}):
        pytest.skip("OpenBLAS runs the same dot kernel under OPENBLAS_CORETYPE=Prescott here")
    theirs = _record_in_subprocess("pancake", tmp_path / "prescott", other)
    _assert_same_run(here("pancake"), theirs, "the Prescott kernels")


def _glibc_has_an_fma_variant() -> bool:
    masked = subprocess.run(
        [sys.executable, "-c", "from vrdemo.record.machine import libm_digest as d; print(d())"],
        env={**os.environ, "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA"},
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    return masked != machine_facts()["libm"]


@pytest.mark.skipif(platform.libc_ver()[0] != "glibc", reason="glibc's CPU variants of libm")
def test_the_math_library_is_the_limit_and_meta_json_names_it(
    here: Callable[[str], dict[str, Any]], tmp_path: Path
) -> None:
    # glibc picks its FMA variants of sin, cos, exp, ... on CPUs with FMA; GLIBC_TUNABLES makes
    # it pick the others here, as on a CPU without FMA.
    if not _glibc_has_an_fma_variant():
        pytest.skip("this CPU has no FMA, or glibc no FMA variants: one libm variant only")
    theirs = _record_in_subprocess(
        "pancake", tmp_path / "no-fma", {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA"}
    )
    ours = here("pancake")
    assert first_difference(ours["state"], theirs["state"]) is not None
    assert differences(theirs["platform"]) == [
        f"libm: {theirs['platform']['libm']} → {ours['platform']['libm']}"
    ]


def test_machine_facts_name_what_differs() -> None:
    here = machine_facts()
    assert set(REQUIRED) <= set(here)
    assert differences(dict(here)) == []
    other = {**here, "pybullet": "3.2.6"}
    other.pop("libm")
    assert differences(other) == [
        f"libm: not recorded → {here['libm']}",
        f"pybullet: 3.2.6 → {here['pybullet']}",
    ]


def test_a_restored_pybullet_state_does_not_continue_the_run_it_was_saved_from() -> None:
    # Why a replay re-simulates from the seed or the take's commands and carries no state
    # snapshots (docs/reproducibility.md): PyBullet's own saveState/restoreState, in the same
    # process, gives another next step than the run it saved (its solver's warm start and the
    # contact manifolds are not part of the state). Should this ever fail, snapshots would be
    # worth carrying.
    scenario = TaskScenario("pancake")
    world, demo = scenario.build(episode_seed(BASE_SEED, 0))
    try:
        for _ in range(240):  # the hand on its way, the bottle and the pan resting on the table
            demo.act()
            world.step()
        saved = pb.saveState(physicsClientId=world.client)
        pb.stepSimulation(physicsClientId=world.client)
        continued = state_digest(world.client)
        pb.restoreState(stateId=saved, physicsClientId=world.client)
        pb.stepSimulation(physicsClientId=world.client)
        assert state_digest(world.client) != continued
    finally:
        world.close()
