"""Figures of scans, maps and checks for the workbook notebooks (physics-free): curves
over a scanned parameter, heat maps, the Eq. (63) circle, stacked and reference panels,
conservation drifts, scatter plots and the JupyterLab explorer.

Split from :mod:`stagesep_core.figures.plots` (which re-exports every name here, so notebooks call
``plots.heatmap``); the session's units, styles and :func:`~stagesep_core.figures.plots.show` are
that module's.
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

from ..inputs import units as _units
from .plots_base import (CASE_STYLE, DEG, WIDTH, cv, fig2, fig2_panels, fmt, label_of,  # noqa: F401
                         legend_below, mark_release_times, mark_x, mark_x_stacked, session_units,
                         show, style_of, unit)

__all__ = ["fig2_columns", "lines", "lines_panels", "heatmap", "scatter_circle", "pitch_inertia", "heatmap_pair", "stacked",
           "explorer", "reference_panels", "relative_spread", "max_deviation", "conservation",
           "scatter"]


def lines(x, ys: Mapping[str, np.ndarray], *, xlabel: str, ylabel: str,
          title: str | None = None, styles: Mapping[str, dict] | None = None,
          hlines: Mapping[str, float] | None = None, vlines: Mapping[str, float] | None = None,
          logy: bool = False, ylim=None, xlim=None, size=(WIDTH, 2.9), markers: bool = False,
          ax_fig: tuple | None = None) -> Figure:
    """Several curves y(x) on one axis; ``hlines``/``vlines`` are labelled references
    (vertical ones labelled above the axes); the legend sits below the axes."""
    if ax_fig is None:
        fig = Figure(figsize=size, layout="constrained")
        ax = fig.subplots()
    else:
        fig, ax = ax_fig
    for name, y in ys.items():
        kw = dict(styles.get(name, {})) if styles else {}
        if markers:
            kw.setdefault("marker", "o")
            kw.setdefault("ms", 3)
        ax.plot(*(y if isinstance(y, tuple) else (x, y)), label=name, **kw)
    for name, yv in (hlines or {}).items():
        ax.axhline(yv, color="0.3", lw=0.9, ls="--")
        ax.annotate(name, (0.01, yv), xycoords=("axes fraction", "data"), fontsize=7.5,
                    va="bottom", color="0.2")
    if logy:
        ax.set_yscale("log")
    if ylim is not None:
        ax.set_ylim(*ylim)
    if xlim is not None:
        ax.set_xlim(*xlim)
    mark_x(ax, vlines)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if ys and ax_fig is None:
        legend_below(fig, [ax])
    return fig


def fig2_columns(runs: Mapping[str, Sequence], *, tmax: float | None = None,
                 ylims: Sequence | None = None) -> Figure:
    """The paper's Fig. 2 (the panels of :func:`fig2`) for several models side by side:
    a column per model (``{model: results}``), the same scales, the cases styled alike in
    every column and named once in the legend below; dotted verticals: the releases."""
    panels = fig2_panels()
    fig = Figure(figsize=(WIDTH, 1.25 * len(panels) + 0.9), layout="constrained")
    axs = np.atleast_2d(fig.subplots(len(panels), len(runs), sharex=True, sharey="row",
                                     squeeze=False))
    for c, (model, results) in enumerate(runs.items()):
        for i, res in enumerate(results):
            st = style_of(res, "case", i)
            for k, (get, _) in enumerate(panels):
                axs[k, c].plot(res.t, get(res), label=res.vehicle.name, **st)
                mark_release_times(axs[k, c], res, st if len(results) > 1 else None)
        axs[0, c].set_title(f"model {model}")
        axs[-1, c].set_xlabel("time t (s)")
    for k, (_, ylabel) in enumerate(panels):
        axs[k, 0].set_ylabel(ylabel)
        if ylims is not None and ylims[k] is not None:
            axs[k, 0].set_ylim(*ylims[k])
    if tmax is not None:
        axs[-1, 0].set_xlim(0.0, tmax)
    legend_below(fig, axs[0, :1])
    return fig


def lines_panels(panels: Sequence[tuple], *, xlabel: str,
                 styles: Mapping[str, dict] | None = None,
                 vlines: Mapping[str, float] | None = None, height: float = 1.35) -> Figure:
    """Panels of :func:`lines` sharing the x axis, one legend below them; each panel is
    ``({label: y or (x, y)}, ylabel)``; ``vlines`` labelled above the top panel."""
    n = len(panels)
    fig = Figure(figsize=(WIDTH, height * n + 0.7), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for k, (ax, (ys, ylabel)) in enumerate(zip(axs, panels)):
        lines(None, ys, xlabel=xlabel if k == n - 1 else "", ylabel=ylabel, styles=styles,
              vlines=vlines if k == 0 else None, ax_fig=(fig, ax))
        for xv in (vlines or {}).values() if k else ():
            ax.axvline(xv, color="0.3", lw=0.9, ls=":")
    legend_below(fig, axs[:1])
    return fig


def heatmap(x, y, z, *, xlabel: str, ylabel: str, zlabel: str, title: str | None = None,
            contours: Sequence[float] | None = None, points: Mapping[str, tuple] | None = None,
            ax_fig: tuple | None = None, cmap: str = "viridis") -> Figure:
    """Colour map of ``z[len(y), len(x)]`` over the grid, with optional
    contour lines and labelled points ``{label: (x, y)}``."""
    if ax_fig is None:
        fig = Figure(figsize=(WIDTH, 4.0), layout="constrained")
        ax = fig.subplots()
    else:
        fig, ax = ax_fig
    z = np.asarray(z, dtype=float)
    mesh = ax.pcolormesh(np.asarray(x), np.asarray(y), z, shading="nearest", cmap=cmap)
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(zlabel)
    if contours is not None and len(contours):
        cs = ax.contour(np.asarray(x), np.asarray(y), z, levels=list(contours), colors="w",
                        linewidths=0.8)
        ax.clabel(cs, fmt="%g", fontsize=7)
    for name, (px, py) in (points or {}).items():
        ax.plot([px], [py], marker="*", ms=10, color="#ff7f0e", mec="k", mew=0.5)
        ax.annotate(name, (px, py), xytext=(5, 5), textcoords="offset points", fontsize=8,
                    color="w")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    return fig


def scatter_circle(q0, r0, values: Mapping[str, np.ndarray], *, phase_deg, value_label: str,
                   marks: Mapping[str, float] | None = None,
                   styles: Mapping[str, dict] | None = None) -> Figure:
    """Left: the initial-rate points (q0, r0) coloured by the first value set.
    Right: each value set against the phase angle on the circle (deg)."""
    fig = Figure(figsize=(WIDTH, 3.8), layout="constrained")
    ax0, ax1 = fig.subplots(1, 2, width_ratios=[1.0, 1.5])
    first = next(iter(values.values()))
    sc = ax0.scatter(np.asarray(q0) * DEG, np.asarray(r0) * DEG, c=first, s=18, cmap="viridis")
    # below the circle: beside it, its label ran into the right panel's axis label
    cb = fig.colorbar(sc, ax=ax0, location="bottom", shrink=0.9, aspect=25)
    cb.set_label(value_label, fontsize=7.5)
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.set_xlabel("$q_0$ (deg/s)")
    ax0.set_ylabel("$r_0$ (deg/s)")
    for name, y in values.items():
        ax1.plot(phase_deg, y, label=name, **dict((styles or {}).get(name, {})))
    ax1.set_xlabel("phase angle on the Eq. (63) circle (deg)")
    ax1.set_ylabel(value_label)
    ax1.set_xlim(0, 360)
    ax1.set_xticks(range(0, 361, 60))
    mark_x(ax1, marks)
    legend_below(fig, [ax1], ncol=2)
    return fig


def pitch_inertia(results: Sequence, inertia: Mapping[str, np.ndarray]) -> Figure:
    """Pitch inertia of the combined body and rail station l3 against time;
    ``inertia`` maps a result's vehicle name to its I_yyT history."""
    fig = Figure(figsize=(WIDTH, 3.3), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for i, res in enumerate(results):
        st = style_of(res, "case", i)
        lab = label_of(res, "case")
        if res.vehicle.name in inertia:
            axs[0].plot(res.t, cv(inertia[res.vehicle.name], "inertia"), label=lab, **st)
        axs[1].plot(res.t, cv(res.l3, "length"), label=lab, **st)
    axs[0].set_ylabel(f"pitch inertia\n$I_{{yyT}}$ ({unit('inertia')})")
    axs[1].set_ylabel(f"rear-shoe rail\nstation $l_3$ ({unit('length')})")
    axs[1].set_xlabel("time t (s)")
    legend_below(fig, axs[:1])
    return fig


def heatmap_pair(x, y, z_left, z_right, *, xlabel: str, ylabel: str, zlabels: tuple[str, str],
                 contour_z=None, contour_levels: Sequence[float] | None = None,
                 contour_label: str | None = None,
                 points: Mapping[str, tuple] | None = None) -> Figure:
    """Two colour maps side by side over the same grid; optional contour lines
    of a third field ``contour_z`` drawn on both."""
    fig = Figure(figsize=(WIDTH, 3.5), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, z, zl in zip(axs, (z_left, z_right), zlabels):
        z = np.asarray(z, dtype=float)
        mesh = ax.pcolormesh(np.asarray(x), np.asarray(y), z, shading="gouraud", cmap="viridis")
        # below its map: beside it, the left bar's label ran into the right map
        cb = fig.colorbar(mesh, ax=ax, location="bottom", shrink=0.9, aspect=30)
        cb.set_label(zl, fontsize=7.5)
        if contour_z is not None and contour_levels:
            cs = ax.contour(np.asarray(x), np.asarray(y), np.asarray(contour_z, dtype=float),
                            levels=list(contour_levels), colors="w", linewidths=0.8)
            ax.clabel(cs, fmt="%g°", fontsize=6.5)
        for name, (px, py) in (points or {}).items():
            ax.plot([px], [py], marker="*", ms=10, color="#ff7f0e", mec="k", mew=0.5)
            ax.annotate(name, (px, py), xytext=(5, -10), textcoords="offset points", fontsize=7,
                        color="w")
        ax.set_xlabel(xlabel)
        ax.grid(False)
    axs[0].set_ylabel(ylabel)
    if contour_label:
        fig.suptitle(f"white lines: {contour_label}", fontsize=8)
    return fig


def stacked(x, panels: Sequence[tuple], *, xlabel: str,
            vlines: Mapping[str, float] | None = None, markers: bool = True) -> Figure:
    """Panels sharing an x axis; each panel is ``({label: y}, ylabel)``; a panel
    with several curves gets its legend, one-curve panels say it in the label."""
    n = len(panels)
    fig = Figure(figsize=(WIDTH, 1.5 * n + 0.6), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for ax, (series, ylabel) in zip(axs, panels):
        for j, (name, y) in enumerate(series.items()):
            ax.plot(x, y, label=name, marker="o" if markers else None, ms=3,
                    ls=["-", "--", "-.", ":"][j % 4])
        ax.set_ylabel(ylabel)
        if len(series) > 1:
            ax.legend(loc="best", fontsize=7)
    for ax in axs:
        ax.set_xlim(x[0], x[-1])
    mark_x_stacked(axs, vlines)
    axs[-1].set_xlabel(xlabel)
    return fig


def _slider_step(span: float) -> float:
    """A round step (1, 2 or 5 x 10^k) giving about 100 positions over ``span``."""
    k = math.floor(math.log10(span / 100.0))
    return min((m * 10.0 ** k for m in (1, 2, 5, 10)), key=lambda st: abs(span / st - 100))


def explorer(run, *, spacing: tuple, spin: tuple):
    """ipywidgets sliders for the shoe spacing (in the session's length unit: ft, or m
    for an SI study) and the spin (rad/s) that redraw :func:`fig2` for
    ``run(spacing, spin) -> SeparationResult`` (JupyterLab); ``run`` gets core values
    (ft, rad/s).

    ``spacing`` and ``spin`` are ``(min, max, value)`` in core units (ft, rad/s).
    """
    import ipywidgets as widgets      # here: only JupyterLab's sliders need it (0.3 s)
    from IPython.display import display

    length = _units.unit("length", session_units())
    s_lo, s_hi, s_val = (float(cv(x, "length")) for x in spacing)
    p_lo, p_hi, p_val = spin
    s_step, p_step = _slider_step(s_hi - s_lo), _slider_step(p_hi - p_lo)
    digits = max(0, -math.floor(math.log10(s_step)))
    w_s = widgets.FloatSlider(value=s_val, min=s_lo, max=s_hi, step=s_step,
                              description=f"spacing ({length})", continuous_update=False,
                              readout_format=f".{digits}f")
    w_p = widgets.FloatSlider(value=p_val, min=p_lo, max=p_hi, step=p_step,
                              description="spin (rad/s)", continuous_update=False,
                              readout_format=".1f")
    out = widgets.Output()

    def redraw(change=None):
        res = run(_units.from_display(w_s.value, "length", session_units()), w_p.value)
        s = res.summary()
        with out:
            out.clear_output(wait=True)
            show(fig2([res], title=f"spacing {w_s.value:.{digits}f} {length}, "
                                   f"spin {w_p.value:.1f} rad/s"),
                 f"Model {res.model}: roll between releases {s['roll_between_releases_deg']:.0f} "
                 f"deg; lateral rate at rear release "
                 f"{s['upper_lateral_rate_at_rear_release_deg_s']:.2f} deg/s; "
                 f"coning angle {s['coning_angle_at_rear_release_deg']:.2f} deg.")

    w_s.observe(redraw, names="value")
    w_p.observe(redraw, names="value")
    display(widgets.VBox([widgets.HBox([w_s, w_p]), out]))
    redraw()
    return w_s, w_p


def reference_panels(x, panels: Sequence[Mapping], *, xlabel: str,
                     vlines: Mapping[str, float] | None = None) -> Figure:
    """Panels of curves against ``x`` with an optional reference band; one legend
    for the figure, below it.

    Each panel is a mapping with ``series`` ({label: y}, where a 2-D ``y`` of
    shape (len(x), k) draws k curves labelled ``label``, column j as
    ``label j+1``), ``ylabel``, optional ``band`` = (value, half_width, label)
    drawn as a grey band, optional ``logy`` and ``styles`` ({label: kwargs}).
    """
    n = len(panels)
    fig = Figure(figsize=(WIDTH, 1.5 * n + 0.9), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    ls_cycle = ["-", "--", "-.", ":"]
    # a case column's curve carries a marker (one per column): a 1-D curve of the same
    # colour and line style (a model's misfit) never looks like one of its cases
    mk_cycle, every = ["o", "s", "^", "D"], max(1, len(x) // 8)
    for ax, panel in zip(axs, panels):
        styles = panel.get("styles", {})
        for name, y in panel["series"].items():
            y = np.asarray(y, dtype=float)
            st = dict(styles.get(name, {}))
            if y.ndim == 2:
                for j in range(y.shape[1]):
                    kw = dict(st)
                    kw.setdefault("ls", ls_cycle[j % 4])
                    kw.update(marker=mk_cycle[j % 4], ms=3.5, markevery=(j % every, every))
                    ax.plot(x, y[:, j], label=f"{name}, {panel.get('column_prefix', 'case')} {j + 1}", **kw)
            else:
                ax.plot(x, y, label=name, **st)
        band = panel.get("band")
        if band is not None:
            value, half, label = band
            ax.axhspan(value - half, value + half, color="0.85", zorder=0, label=label)
            ax.axhline(value, color="0.45", lw=0.8, zorder=0)
        if panel.get("logy"):
            ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"])
        ax.set_xlim(x[0], x[-1])
    mark_x_stacked(axs, vlines)
    axs[-1].set_xlabel(xlabel)
    legend_below(fig, axs, ncol=4)
    return fig


def relative_spread(x) -> float:
    """(max - min) / |first value| of a history (a drift measure, dimensionless)."""
    x = np.asarray(x, dtype=float)
    return float((x.max() - x.min()) / abs(x[0]))


def max_deviation(vectors) -> float:
    """max_t |v(t) - v(0)| / |v(0)| of a history of vectors, shape (n, k)."""
    v = np.asarray(vectors, dtype=float)
    return float(np.linalg.norm(v - v[0], axis=1).max() / np.linalg.norm(v[0]))


def conservation(results: Sequence, labels: Sequence[str]) -> Figure:
    """Energy bookkeeping and angular momentum of results that track them:
    kinetic energy E and E + friction work W (relative to E(0)), and the
    change of the angular-momentum vector |H(t) - H(0)| / |H(0)|."""
    fig = Figure(figsize=(WIDTH, 4.0), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    e_unit = unit("energy")
    for i, (res, lab) in enumerate(zip(results, labels)):
        st = list(CASE_STYLE.values())[i % 3]
        e0 = res.energy[0]
        axs[0].plot(res.t, cv(res.energy - e0, "energy"), label=f"{lab}: $E - E_0$", **st)
        axs[0].plot(res.t, cv(-res.friction_work, "energy"), color=st["color"], lw=0.8, ls=":",
                    label=f"{lab}: $-W$ (friction work)")
        axs[1].plot(res.t, (res.energy + res.friction_work - e0) / abs(e0), **st)
        h = np.asarray(res.angular_momentum)
        axs[2].plot(res.t, np.linalg.norm(h - h[0], axis=1) / np.linalg.norm(h[0]), **st)
        for ax in axs:
            mark_release_times(ax, res, st)
    axs[0].set_ylabel(f"energy change\n({e_unit})")
    axs[1].set_ylabel("$(E + W - E_0)/E_0$")
    axs[2].set_ylabel("$|H - H_0|/|H_0|$")
    axs[2].set_xlabel("time t (s)")
    legend_below(fig, axs[:1], ncol=2)
    return fig


def scatter(x, y, c, *, xlabel: str, ylabel: str, clabel: str,
            overlay: Mapping[str, tuple] | None = None,
            vlines: Mapping[str, float] | None = None) -> Figure:
    """Points (x, y) coloured by ``c``, with optional labelled curves ``{label: (x, y)}``."""
    fig = Figure(figsize=(WIDTH, 3.2), layout="constrained")
    ax = fig.subplots()
    sc = ax.scatter(np.asarray(x), np.asarray(y), c=np.asarray(c), s=5, cmap="viridis",
                    alpha=0.8, linewidths=0)
    cb = fig.colorbar(sc, ax=ax)
    cb.set_label(clabel)
    for name, (ox, oy) in (overlay or {}).items():
        ax.plot(ox, oy, color="k", lw=1.4, label=name)
    mark_x(ax, vlines)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if overlay:
        legend_below(fig, [ax])
    return fig
