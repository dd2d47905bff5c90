"""The knowledge base: binds the rule engine to a dataset's event graphs and raw data."""

from vrdemo.dataset import DatasetError
from vrdemo.kb.knowledge_base import KnowledgeBase

__all__ = ["DatasetError", "KnowledgeBase"]
