"""The `vrdemo` command line: thin wrappers that parse options and call the packages.

One module per group of commands; each registers its commands on :data:`app` when imported,
and ``vrdemo --help`` lists them in the order of the imports below.
"""

# isort: off
from vrdemo.cli.app import app, one_line_summaries
from vrdemo.cli import query, record, viz, export
from vrdemo.cli import why
from vrdemo.cli import check
from vrdemo.cli import studio
from vrdemo.cli import demonstrate

# isort: on

one_line_summaries()

__all__ = ["app", "check", "demonstrate", "export", "query", "record", "studio", "viz", "why"]
