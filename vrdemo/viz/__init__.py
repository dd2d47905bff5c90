"""Plots and renders of recorded demonstrations, read through the knowledge base.

One module per figure family (the paper's figures):

- timeline: the events of an episode (Fig. 3);
- trajectory: a model's path with its orientation, and particles (Fig. 4);
- shapes: pancakes from above by roundness class, with the pour (Fig. 5);
- pour: pour trajectories by roundness class and the drift per class (Fig. 6);
- sauce: sauce before and after spreading, with the spoon's path (Fig. 7);
- render: an episode re-created from its logged poses and rendered to frames.

selection says which episodes and instants a figure draws (an episode id or a rule goal);
plots ties them together for `vrdemo plot`.
"""

from vrdemo.viz.errors import OutputError, SelectionError, VizError, WorldMismatch
from vrdemo.viz.figures import Plot
from vrdemo.viz.plots import KINDS, PlotRequest, make_plot

__all__ = [
    "KINDS",
    "OutputError",
    "Plot",
    "PlotRequest",
    "SelectionError",
    "VizError",
    "WorldMismatch",
    "make_plot",
]
