"""The rule language: terms, parser, engine, built-ins, Allen relations. Knows nothing of RDF.

from vrdemo.logic import Program
program = Program.from_file("rules/example.dl")
program.ask("path(a, Y)")          # [{'Y': 'b'}, ...]
"""

from vrdemo.logic.errors import BudgetExceeded, Location, RuleError
from vrdemo.logic.program import Answer, Program, Query
from vrdemo.logic.terms import IRI, String
from vrdemo.logic.values import Compound, Unbound

__all__ = [
    "IRI",
    "Answer",
    "BudgetExceeded",
    "Compound",
    "Location",
    "Program",
    "Query",
    "RuleError",
    "String",
    "Unbound",
]
