"""The machine facts an episode's numbers depend on, kept in its meta.json as `platform`.

The same seed and code give the same episode, bit for bit, on every machine whose facts in
`REQUIRED` are the same (docs/reproducibility.md, where the evidence is). The simulation loop
uses no BLAS (vrdemo.sim.portable), so neither the CPU's vector extensions nor the BLAS build
count; what counts is PyBullet's build and the C math library that PyBullet and Python's
`math` call (`sin`, `cos`, `acos`, `atan2`, `exp`, `log`, `pow`, ...). glibc picks one of
several implementations of these when it loads, by the CPU (with FMA or without), and they
round differently: so the library is identified by what it computes, a digest of its results
on fixed arguments (`libm`), not by its version alone.
"""

from __future__ import annotations

import hashlib
import math
import platform
import random
import struct
from functools import lru_cache
from importlib import metadata

import numpy as np

#: The facts that must agree for two machines to record the same episode from the same seed.
REQUIRED = ("machine", "libm", "pybullet", "numpy")

#: Argument sets for the math library's digest: enough that an implementation that rounds
#: differently shows (glibc 2.36's FMA and SSE2 variants differ in one of about 240 sets).
LIBM_SAMPLES = 2000


@lru_cache(maxsize=1)
def libm_digest() -> str:
    """A digest of the C math library's results on fixed arguments (16 hex digits)."""
    draw = random.Random(20261218)  # Python's own generator: the same arguments everywhere
    digest = hashlib.sha256()
    for _ in range(LIBM_SAMPLES):
        x, y = draw.uniform(-10.0, 10.0), draw.uniform(-10.0, 10.0)
        unit, positive = draw.uniform(-1.0, 1.0), draw.uniform(1e-3, 50.0)
        values = (
            math.sin(x), math.cos(x), math.tan(x), math.atan(x), math.atan2(y, x),
            math.acos(unit), math.asin(unit), math.exp(x), math.log(positive),
            math.pow(positive, 3.0 * unit),
        )  # fmt: skip
        digest.update(struct.pack("10d", *values))
    return digest.hexdigest()[:16]


def _version(package: str) -> str:
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        return "unknown"


@lru_cache(maxsize=1)
def machine_facts() -> dict[str, str]:
    """This machine's facts (the `platform` of meta.json): those in REQUIRED, and the C
    library, system and Python version for a reader's information."""
    libc, libc_version = platform.libc_ver()
    return {
        "machine": platform.machine(),
        "system": platform.system(),
        "libc": f"{libc} {libc_version}".strip() or "unknown",
        "libm": libm_digest(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "pybullet": _version("pybullet"),
    }


def differences(recorded: dict[str, str], here: dict[str, str] | None = None) -> list[str]:
    """The required facts in which a recording's machine and this one (or `here`) differ,
    each as "name: recorded → here"; empty when the same seed must give the same episode."""
    here = machine_facts() if here is None else here
    return [
        f"{name}: {recorded.get(name, 'not recorded')} → {here[name]}"
        for name in REQUIRED
        if recorded.get(name) != here[name]
    ]
