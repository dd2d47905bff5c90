"""Writing Python source to ``exec``: what the clause compiler and the set-at-a-time evaluator
share. Values the code needs are passed in its namespace by name (``K0``, ``K1``, …), never
written into the source, except integers and atoms, whose ``repr`` is an exact literal: no
text from a rule becomes code."""

from __future__ import annotations


class SourceWriter:
    """Lines of indented source, fresh local names and named constants."""

    def __init__(self) -> None:
        self.lines: list[str] = []
        self.consts: dict[str, object] = {}  # name in the namespace -> value
        self.temp = 0

    def emit(self, indent: int, line: str) -> None:
        self.lines.append("    " * indent + line)

    def fresh(self, prefix: str = "x") -> str:
        self.temp += 1
        return f"{prefix}{self.temp}"

    def const(self, value: object) -> str:
        """A literal for an atom or a small integer, else the name the value is passed by
        (an integer of thousands of digits has no repr: Python limits the conversion)."""
        if type(value) is str or (type(value) is int and -(2**63) <= value < 2**63):
            return repr(value)
        name = f"K{len(self.consts)}"
        self.consts[name] = value
        return name
