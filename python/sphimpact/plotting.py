"""matplotlib for the cases' figures: pyplot on the Agg backend (files only, no screen), imported
only when a figure is drawn."""
from __future__ import annotations


def pyplot():
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
