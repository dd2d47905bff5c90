"""vrdemo: demonstrations of everyday manipulation, recorded in physics, queried with rules.

from vrdemo import KnowledgeBase
kb = KnowledgeBase.open("data/sample")
kb.consult("rules/pancake.dl")
kb.ask("pancake_success(Ep)")
"""

from vrdemo.kb import DatasetError, KnowledgeBase
from vrdemo.logic import Program, RuleError

__version__ = "0.1.0"
__all__ = ["DatasetError", "KnowledgeBase", "Program", "RuleError", "__version__"]
