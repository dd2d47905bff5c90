"""`python -m vrdemo`: the same as the `vrdemo` command."""

from vrdemo.cli import app

app(prog_name="vrdemo")
