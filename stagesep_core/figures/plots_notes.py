"""A figure a notebook leaves out, in its place: the number, the label and the reason.

The text of a notebook refers to its figures by label (``{fig:fig2-b}``); a figure
that cannot be drawn for the vehicle (a reduced model refused by its exact-only
mass properties) would leave a dangling reference and stop the report's merge.
:func:`left_out` shows a small panel naming what is missing, under the usual
numbered caption that says why (issue 14: "each chapter says why a part is left out").
"""

from __future__ import annotations

import textwrap

from matplotlib.figure import Figure

from . import plots

__all__ = ["left_out"]


def left_out(caption: str, reason: str, label: str | None = None) -> None:
    """Display a numbered placeholder for a figure left out, and why.

    Parameters
    ----------
    caption : str
        The caption the figure would have had.
    reason : str
        Why it is left out (one line; shown in the caption and on the panel).
    label : str, optional
        The figure's label, so references to it still resolve.
    """
    # a Figure, as every other figure of the workbook, not pyplot's: JupyterLab's inline
    # backend would show a pyplot figure again at the cell's end ("<Figure ... with 0 Axes>")
    fig = Figure(figsize=(6.4, 0.9))
    fig.text(0.5, 0.5, "\n".join(textwrap.wrap(f"left out: {reason}", 90)[:3]),
             ha="center", va="center", fontsize=8, color="0.3", usetex=False,
             parse_math=False)
    plots.show(fig, f"{caption} Left out: {reason}", label=label)
