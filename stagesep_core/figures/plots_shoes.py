"""Figures of the compliant guide shoes (issue 27): shoe forces against time with and
without free play (notebook 01), and the tip-off rate, pointing and shoe-force peaks
against free play (the report).  The runs come from :mod:`stagesep_core.studies.shoes`."""

from __future__ import annotations

import numpy as np

from . import plots_base as pb

__all__ = ["shoe_forces_figure", "free_play_figure"]


def _note(setting) -> str:
    k, c_d, zeta, illustrative = setting
    damping = f"ζ = {zeta:g}" if zeta else f"c_d = {pb.cv(c_d, 'damping'):.4g} {pb.unit('damping')}"
    text = f"k = {pb.cv(k, 'stiffness'):.3g} {pb.unit('stiffness')}, {damping}"
    return text + (" (illustrative: the vehicle states no stiffness)" if illustrative else "")


def shoe_forces_figure(results, labels, setting):
    """Rear and front shoe forces (l2 magnitude) against time, phases 1-2, one line per
    result (e.g. rigid, no play, with play); a matplotlib Figure."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.2))
    axs = fig.subplots(2, 1, sharex=True)
    for res, label in zip(results, labels):
        m = res.phase <= 2
        t = res.t[m]
        axs[0].plot(t, pb.cv(np.hypot(res.f1[m], res.g1[m]), "force"), lw=0.9, label=label)
        axs[1].plot(t, pb.cv(np.hypot(res.f2[m], res.g2[m]), "force"), lw=0.9, label=label)
    axs[0].set_ylabel(f"rear shoe, {pb.unit('force')}")
    axs[1].set_ylabel(f"front shoe, {pb.unit('force')}")
    axs[1].set_xlabel("time, s")
    axs[0].set_yscale("symlog", linthresh=pb.cv(100.0, "force"))
    axs[0].legend(fontsize=7)
    fig.suptitle(_note(setting), fontsize=8)
    return fig


def free_play_figure(scan, setting):
    """Tip-off rate, pointing and shoe-force peaks against free play (mm), rigid shoes as
    dashed lines; a matplotlib Figure."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 5.0))
    axs = fig.subplots(3, 1, sharex=True)
    mm = np.asarray(scan["free_play"]) * 304.8
    rigid = scan["rigid"]
    for ax, key, label in ((axs[0], "upper_lateral_rate_at_rear_release_deg_s", "tip-off rate, deg/s"),
                           (axs[1], "upper_momentum_pointing_deg", "pointing, deg")):
        ax.plot(mm, scan[key], "o-", ms=3)
        ax.axhline(rigid[key], ls="--", lw=0.8, color="0.4", label="rigid shoes")
        ax.set_ylabel(label)
    axs[0].legend(fontsize=7)
    for key, name in (("rear_shoe_force_peak_lb", "rear"), ("front_shoe_force_peak_lb", "front")):
        axs[2].plot(mm, pb.cv(scan[key], "force"), "o-", ms=3, label=f"{name} shoe")
    axs[2].set_yscale("log")
    axs[2].set_ylabel(f"force peak, {pb.unit('force')}")
    axs[2].set_xlabel("free play δ (dead-band radius), mm")
    axs[2].legend(fontsize=7)
    fig.align_ylabels(axs)
    fig.suptitle(_note(setting), fontsize=8)
    return fig
