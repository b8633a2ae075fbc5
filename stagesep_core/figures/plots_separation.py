"""Figures and tables of the separation system (notebook 06; issue 16).

No physics: the spring law is :mod:`stagesep_core.models.separation_forces`'s; the runs
behind the tip-off and tail-off figures are :mod:`stagesep_core.studies.separation_system`'s
(re-exported here for notebook 06), these functions draw their results.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from . import plots
from ..models.params import params_from_vehicle
from ..models.separation_forces import spring_force
from ..studies.separation_system import mismatch_tipoff, quiet_vehicle, tail_off_margin  # noqa: F401

__all__ = ["force_against_stroke", "velocity_and_gap", "mismatch_tipoff", "mismatch_figure",
           "tail_off_margin", "quiet_vehicle"]


def force_against_stroke(vehicle) -> Figure:
    """Each spring's force against its extension, to 1.2 x its stroke."""
    P = params_from_vehicle(vehicle)
    fig = Figure(figsize=(6.4, 3.4))
    ax = fig.subplots()
    springs = vehicle.separation.springs
    top = 1.2 * max(s.stroke for s in springs)
    e = np.linspace(0.0, top, 400)
    for k, s in enumerate(springs):
        f = np.array([spring_force(P, k, x) for x in e])
        ax.plot(plots.cv(e, "length"), plots.cv(f, "force"),
                label=f"spring {k + 1} ({np.degrees(s.azimuth):.0f} deg)")
    ax.set_xlabel(f"extension ({plots.unit('length')})")
    ax.set_ylabel(f"force ({plots.unit('force')})")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    return fig


def velocity_and_gap(results, labels) -> Figure:
    """Relative axial velocity (ṡ; after rear release the rear-shoe point's) and the gap
    (the interface's travel along the lower axis since t = 0) against time."""
    fig = Figure(figsize=(6.4, 5.0))
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for r, lab in zip(results, labels):
        ax1.plot(r.t, plots.cv(r.dx, "speed"), label=lab)
        ax2.plot(r.t, plots.cv(r.l3 - r.vehicle.guide.l30, "length"), label=lab)
        for ax in (ax1, ax2):
            ax.axvline(r.t_rear_release, ls=":", lw=0.8, color="grey")
    ax1.set_ylabel(f"relative velocity ({plots.unit('speed')})")
    ax2.set_ylabel(f"gap ({plots.unit('length')})")
    ax2.set_xlabel("time (s)")
    ax1.legend(fontsize="small")
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3)
    return fig


def mismatch_figure(data: dict) -> Figure:
    """The tip-off rate against one spring's force mismatch."""
    fig = Figure(figsize=(6.4, 3.2))
    ax = fig.subplots()
    ax.plot(data["mismatch_pct"], data["rate_deg_s"], "o-")
    ax.set_xlabel("force mismatch of one spring (%)")
    ax.set_ylabel("upper lateral rate at rear release (deg/s)")
    ax.grid(alpha=0.3)
    return fig
