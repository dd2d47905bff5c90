"""vrdemo: demonstrations of everyday manipulation, recorded in physics, queried with rules."""

__version__ = "0.1.0"
