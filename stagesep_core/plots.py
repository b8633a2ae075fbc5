"""Presentation helpers for the workbook notebooks and the report (physics-free).

Everything here takes :class:`~stagesep_core.result.SeparationResult` objects,
vehicles or plain arrays and returns matplotlib figures or Markdown text.  No
equation of motion, force or derived physical quantity is computed here: the
histories come from the result objects, and this module only converts units
(rad -> deg) and draws.

Figures are built with :class:`matplotlib.figure.Figure` (no pyplot state), so
they never pop up twice in a notebook and render the same under any backend.
:func:`show` writes them as PNG with fixed DPI and without the "Software"
metadata, which keeps the report byte-reproducible.

Captions are numbered per kernel session ("Figure 1.", "Table 1.", ...); the
report build renumbers them across the merged document.
"""

from __future__ import annotations

import io
import math
from typing import Iterable, Mapping, Sequence

import numpy as np
from matplotlib.figure import Figure

__all__ = [
    "DEG",
    "phase_slice",
    "summary_table",
    "heatmap_pair",
    "stacked",
    "explorer",
    "pitch_inertia",
    "fig2_limits",
    "setup",
    "show",
    "table",
    "markdown",
    "reset_numbering",
    "vehicle_table",
    "fig2",
    "phase1_rates",
    "shoe_forces",
    "friction_and_dx",
    "phase2_rates",
    "phase2_angles",
    "rear_shoe_force",
    "lines",
    "heatmap",
    "scatter_circle",
    "history_panels",
]

#: degrees per radian (unit conversion only)
DEG = 180.0 / math.pi

#: PNG resolution of notebook/report figures, dots per inch.
DPI = 120

#: Width of the standard full-width figure, inch.
WIDTH = 7.0

_counters = {"Figure": 0, "Table": 0}

# Colours and line styles per case / model, stable across all figures.
CASE_STYLE = {
    1: dict(color="#1f77b4", ls="-"),
    2: dict(color="#d62728", ls="--"),
    3: dict(color="#2ca02c", ls="-."),
}
MODEL_STYLE = {
    "longren": dict(color="#d62728", ls="--"),
    "exact": dict(color="#1f77b4", ls="-"),
    "corrected": dict(color="#2ca02c", ls=":"),
}
PHASE_SHADE = {2: "#f2f2f2"}


def setup() -> None:
    """Set matplotlib style for the workbook (fonts, grid, sizes).

    Only rcParams; call once at the top of a notebook.
    """
    import matplotlib as mpl

    mpl.rcParams.update({
        "figure.dpi": DPI,
        "savefig.dpi": DPI,
        "font.size": 9.0,
        "axes.titlesize": 9.5,
        "axes.labelsize": 9.0,
        "legend.fontsize": 8.0,
        "xtick.labelsize": 8.0,
        "ytick.labelsize": 8.0,
        "axes.grid": True,
        "grid.alpha": 0.35,
        "lines.linewidth": 1.3,
        "svg.hashsalt": "stagesep",
        "path.simplify": True,
    })
    reset_numbering()


def reset_numbering() -> None:
    """Restart figure and table numbering at 1."""
    for k in _counters:
        _counters[k] = 0


def _next(kind: str) -> int:
    _counters[kind] += 1
    return _counters[kind]


def png_bytes(fig: Figure) -> bytes:
    """The figure as PNG bytes (fixed DPI, tight box, no Software metadata)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight",
                metadata={"Software": None})
    return buf.getvalue()


def show(fig: Figure, caption: str) -> None:
    """Display ``fig`` as a PNG with a numbered caption below it."""
    from IPython.display import Image, Markdown, display

    n = _next("Figure")
    display(Image(data=png_bytes(fig), format="png"))
    display(Markdown(f"**Figure {n}.** {caption}"))


def markdown(text: str) -> None:
    """Display Markdown text (used for generated prose such as findings)."""
    from IPython.display import Markdown, display

    display(Markdown(text))


def _md_cell(x) -> str:
    return str(x).replace("|", "\\|")


def table_markdown(headers: Sequence[str], rows: Iterable[Sequence], caption: str,
                   align: str | None = None, number: int | None = None) -> str:
    """A Markdown table with a "**Table n.** caption" line above it.

    ``rows`` hold already formatted strings (format numbers with explicit
    formats before calling).  ``align`` is one character per column, ``l`` or
    ``r`` (default: first column left, the rest right).
    """
    headers = list(headers)
    ncol = len(headers)
    align = align or ("l" + "r" * (ncol - 1))
    if len(align) != ncol:
        raise ValueError("align needs one character per column")
    body = []
    for row in rows:
        row = [_md_cell(c) for c in row]
        if len(row) != ncol:
            raise ValueError(f"row {row!r} has {len(row)} cells, expected {ncol}")
        body.append(row)
    head = [_md_cell(h) for h in headers]
    # Dash counts proportional to the widest entry: pandoc sizes wide tables by them.
    width = [max([_visible_len(head[j])] + [_visible_len(r[j]) for r in body]) for j in range(ncol)]
    rule = []
    for a, w in zip(align, width):
        # text columns wrap (capped share); numbers get a little room so they never wrap
        d = "-" * (max(3, min(w, 32)) if a == "l" else max(3, w + 2))
        rule.append(d + ":" if a == "r" else (":" + d + ":" if a == "c" else ":" + d))
    lines_ = [f"**Table {number}.** {caption}" if number is not None else caption, "",
              "| " + " | ".join(head) + " |",
              "| " + " | ".join(rule) + " |"]
    lines_ += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines_) + "\n"


def _visible_len(text: str) -> int:
    """Rough printed width of a cell (math and markup count less than their source)."""
    import re

    t = re.sub(r"\$([^$]*)\$", lambda m: "x" * max(1, len(re.sub(r"\\[a-zA-Z]+|[{}^_]", "", m.group(1)))), text)
    return len(t.replace("`", "").replace("**", ""))


def table(headers: Sequence[str], rows: Iterable[Sequence], caption: str,
          align: str | None = None) -> None:
    """Display a numbered Markdown table (see :func:`table_markdown`)."""
    from IPython.display import Markdown, display

    display(Markdown(table_markdown(headers, rows, caption, align, number=_next("Table"))))


def vehicle_table(v, caption: str = "Scanner vehicle data (Table 1 of the paper, labels "
                  "corrected), and the one datum the paper does not give.",
                  number: int | None = 1) -> str:
    """Markdown table of a vehicle's data, in the paper's symbols and units."""
    up, lo, g, c = v.upper, v.lower, v.guide, v.conditions
    rows = [
        ("upper-stage mass", "$m_1$", f"{up.mass:.2f}", "slug"),
        ("lower-stage mass", "$m_2$", f"{lo.mass:.2f}", "slug"),
        ("reduced mass $m_1 m_2/(m_1+m_2)$", "$m_{1,2}$", f"{v.reduced_mass:.3f}", "slug"),
        ("upper-stage roll inertia", "$I_{xx1}$", f"{up.ixx:.2f}", "slug ft$^2$"),
        ("lower-stage roll inertia", "$I_{xx2}$", f"{lo.ixx:.2f}", "slug ft$^2$"),
        ("upper-stage pitch (= yaw) inertia", "$I_{yy1}$", f"{up.iyy:.1f}", "slug ft$^2$"),
        ("lower-stage pitch (= yaw) inertia", "$I_{yy2}$", f"{lo.iyy:.1f}", "slug ft$^2$"),
        ("upper-stage product of inertia", "$I_{xz1}$", f"{up.ixz:.1f}", "slug ft$^2$"),
        ("lower-stage product of inertia (pitch plane)", "$I_{xz2}$", f"{lo.ixz:.1f}",
         "slug ft$^2$"),
        ("upper c.g. to rear shoe", "$l_1$", f"{g.l1:.3f}", "ft"),
        ("upper c.g. to front shoe", "$l_2$", f"{g.l2:.3f}", "ft"),
        ("shoe spacing", "$l_1 - l_2$", f"{g.shoe_spacing:.3f}", "ft"),
        ("lower c.g. to rear-shoe rail point, $t=0$", "$l_{30}$", f"{g.l30:.2f}", "ft"),
        ("lower c.g. to front-shoe rail point, $t=0$", "$l_{40}$", f"{g.l40:.2f}", "ft"),
        ("spin rate", "$p_0$", f"{c.spin:.1f}", "rad/s"),
        ("forward speed of the upper stage", "$u_1$", f"{c.u1:.0f}", "ft/s"),
        ("initial separation velocity", r"$\Delta\dot x_0$", f"{c.dx0:.1f}", "ft/s"),
        ("sliding-friction coefficient", r"$\mu$", f"{c.mu:.2f}", "--"),
        (r"initial rates: any point of the circle $q_0^2 + (r_0 - 0.0285)^2 = 24.5\times10^{-4}$"
         " (Eq. 63)", "$q_0, r_0$", "radius 0.0495", "rad/s"),
        ("rail travel until the front shoes come free (not in the paper)", "--",
         f"{g.phase1_travel:.2f}", "ft"),
    ]
    return table_markdown(["quantity", "symbol", "value", "unit"], rows, caption,
                          align="llrl", number=number)


# --------------------------------------------------------------------------
# result helpers (selection and formatting only)
# --------------------------------------------------------------------------
def phase_slice(res, *phases: int):
    """A copy of ``res`` with only the samples of the given phase numbers."""
    return res.select(*phases)


#: Display format of each headline number (explicit, so tables are stable).
HEADLINE_FORMATS = {
    "t_front_release_s": ".4f",
    "t_rear_release_s": ".4f",
    "roll_between_releases_deg": ".1f",
    "upper_lateral_rate_at_front_release_deg_s": ".3f",
    "upper_lateral_rate_peak_deg_s": ".2f",
    "upper_lateral_rate_at_rear_release_deg_s": ".2f",
    "lower_lateral_rate_at_rear_release_deg_s": ".2f",
    "relative_angle_at_rear_release_deg": ".3f",
    "separation_velocity_decrease_pct": ".2f",
    "friction_peak_phase1_lb": ".1f",
    "friction_peak_phase2_lb": ".1f",
    "tipoff_moment_peak_ft_lb": ".0f",
    "coning_angle_at_rear_release_deg": ".2f",
}


def fmt(value, spec: str) -> str:
    """Format a number; None/NaN as an en dash."""
    if value is None:
        return "--"
    try:
        if not np.isfinite(value):
            return "--"
    except TypeError:
        return str(value)
    text = format(value, spec)
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]  # no "-0.00"
    return text


def decade_bound(x: float) -> str:
    """``"< 1e-10"``: the smallest power of ten above ``|x|`` (stable across machines
    for round-off-sized numbers, unlike their digits)."""
    x = abs(float(x))
    if x == 0.0:
        return "0"
    return f"< 1e{math.floor(math.log10(x)) + 1:+03d}"


def summary_table(results: Sequence, labels: Sequence[str], caption: str,
                  keys: Sequence[str] | None = None) -> None:
    """Numbered table of headline numbers: one row per key, one column per result."""
    from .result import HEADLINE_KEYS, HEADLINE_UNITS

    keys = list(keys or HEADLINE_KEYS)
    sums = [r.summary() if hasattr(r, "summary") else r for r in results]
    rows = []
    for k in keys:
        label, unit = HEADLINE_UNITS[k]
        rows.append([label, unit] + [fmt(s[k], HEADLINE_FORMATS.get(k, ".4g")) for s in sums])
    table(["quantity", "unit"] + list(labels), rows, caption, align="ll" + "r" * len(sums))


# --------------------------------------------------------------------------
# figure helpers
# --------------------------------------------------------------------------
def _label(res, label_by: str) -> str:
    if label_by == "model":
        return res.model
    return res.vehicle.name


def _style(res, key, i: int) -> dict:
    if key == "model":
        return dict(MODEL_STYLE.get(res.model, {}))
    styles = list(CASE_STYLE.values())
    return dict(styles[i % len(styles)])


def _mark_releases(ax, res, style: dict | None = None) -> None:
    kw = dict(color="0.55", lw=0.8, ls=":")
    if style and "color" in style:
        kw["color"] = style["color"]
    for t in (res.t_front_release, res.t_rear_release):
        if t is not None and np.isfinite(t) and res.t[0] <= t <= res.t[-1]:
            ax.axvline(t, **kw)


def history_panels(results: Sequence, panels: Sequence[tuple], *, labels: Sequence[str] | None = None,
                   style_by: str = "case", title: str | None = None, tmax: float | None = None,
                   ylims: Sequence | None = None, height_per_panel: float = 2.0,
                   mark_releases: bool = True, legend_panel: int = 0) -> Figure:
    """Stacked time histories.

    ``panels`` is a list of ``(getter, ylabel)`` where ``getter(res)`` returns
    an array on ``res.t`` (already in display units) or a list of
    ``(array, sublabel)`` pairs for several curves in one panel.
    """
    n = len(panels)
    fig = Figure(figsize=(WIDTH, height_per_panel * n + 0.5), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for i, res in enumerate(results):
        st = _style(res, style_by, i)
        lab = labels[i] if labels is not None else _label(res, style_by)
        for k, (getter, ylabel) in enumerate(panels):
            ax = axs[k]
            y = getter(res)
            if isinstance(y, list):
                for j, (yy, sub) in enumerate(y):
                    ls = ["-", "--", "-.", ":"][j % 4]
                    ax.plot(res.t, yy, color=st.get("color"), ls=ls,
                            label=f"{lab}: {sub}" if len(results) > 1 else sub)
            else:
                ax.plot(res.t, y, label=lab, **st)
            ax.set_ylabel(ylabel)
            if mark_releases:
                _mark_releases(ax, res, st if len(results) > 1 else None)
    if tmax is not None:
        axs[-1].set_xlim(0.0, tmax)
    if ylims is not None:
        for ax, yl in zip(axs, ylims):
            if yl is not None:
                ax.set_ylim(*yl)
    axs[-1].set_xlabel("time t (s)")
    axs[legend_panel].legend(loc="best", ncol=min(3, max(1, len(results))))
    if title:
        axs[0].set_title(title)
    return fig


def fig2(results: Sequence, *, title: str | None = None, tmax: float | None = None,
         ylims: Sequence | None = None, style_by: str = "case") -> Figure:
    """Fig. 2 of the paper: upper-stage lateral rate (deg/s), relative angle
    between the centerlines (deg) and friction force (lb) against time (s).

    Pass the same ``tmax`` and ``ylims`` to two calls to get equal scales.
    Dotted verticals: front- and rear-shoe release of each case.
    """
    panels = [
        (lambda r: r.upper_lateral_rate * DEG, "upper lateral rate\n$(q_1^2+r_1^2)^{1/2}$ (deg/s)"),
        (lambda r: r.relative_angle * DEG, "relative angle (deg)"),
        (lambda r: r.friction, "friction force (lb)"),
    ]
    return history_panels(results, panels, title=title, tmax=tmax, ylims=ylims,
                          style_by=style_by, height_per_panel=1.9)


def common_limits(*figs_results: Sequence, getters: Sequence) -> list[tuple[float, float]]:
    """Shared y-limits (0-based, 5 % headroom) for panels over several result sets."""
    out = []
    for g in getters:
        hi = max(float(np.nanmax(g(r))) for rs in figs_results for r in rs)
        lo = min(float(np.nanmin(g(r))) for rs in figs_results for r in rs)
        lo = min(lo, 0.0)
        span = hi - lo if hi > lo else 1.0
        out.append((lo, hi + 0.05 * span))
    return out


def fig2_limits(*result_sets: Sequence) -> tuple[float, list[tuple[float, float]]]:
    """``(tmax, ylims)`` that put several :func:`fig2` calls on the same scales."""
    getters = [lambda r: r.upper_lateral_rate * DEG, lambda r: r.relative_angle * DEG,
               lambda r: r.friction]
    tmax = max(float(r.t[-1]) for rs in result_sets for r in rs)
    return tmax, common_limits(*result_sets, getters=getters)


def phase1_rates(results: Sequence, *, tmax: float | None = None) -> Figure:
    """Phase-1 pitch and yaw rates q, r (deg/s) of the combined body."""
    panels = [
        (lambda r: r.q1 * DEG, "pitch rate q (deg/s)"),
        (lambda r: r.r1 * DEG, "yaw rate r (deg/s)"),
        (lambda r: r.upper_lateral_rate * DEG, "lateral rate\n$(q^2+r^2)^{1/2}$ (deg/s)"),
    ]
    return history_panels(results, panels, tmax=tmax)


def shoe_forces(res, *, phase: int | None = None) -> Figure:
    """The four shoe forces f1, f2 (pitch plane) and g1, g2 (yaw plane), lb."""
    mask = np.ones_like(res.t, dtype=bool) if phase is None else (res.phase == phase)
    fig = Figure(figsize=(WIDTH, 4.2), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    t = res.t[mask]
    axs[0].plot(t, res.f1[mask], label="$f_1$ (rear shoe)", color="#1f77b4")
    axs[0].plot(t, res.f2[mask], label="$f_2$ (front shoe)", color="#ff7f0e", ls="--")
    axs[0].set_ylabel("pitch-plane force (lb)")
    axs[1].plot(t, res.g1[mask], label="$g_1$ (rear shoe)", color="#1f77b4")
    axs[1].plot(t, res.g2[mask], label="$g_2$ (front shoe)", color="#ff7f0e", ls="--")
    axs[1].set_ylabel("yaw-plane force (lb)")
    axs[1].set_xlabel("time t (s)")
    for ax in axs:
        ax.legend(loc="upper right", ncol=2)
        _mark_releases(ax, res)
    axs[0].set_title(f"{res.vehicle.name}, model {res.model}")
    return fig


def friction_and_dx(results: Sequence, *, bound: Mapping | None = None,
                    tmax: float | None = None) -> Figure:
    """Friction force (lb) and separation velocity (ft/s) against time.

    ``bound`` maps a result's vehicle name to an array on its time base drawn
    thin in the friction panel (e.g. the Eq. 28 maximum-friction bound).
    """
    fig = Figure(figsize=(WIDTH, 4.2), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for i, res in enumerate(results):
        st = _style(res, "case", i)
        axs[0].plot(res.t, res.friction, label=res.vehicle.name, **st)
        if bound and res.vehicle.name in bound:
            axs[0].plot(res.t, bound[res.vehicle.name], color=st["color"], lw=0.7, alpha=0.6,
                        label=f"{res.vehicle.name}: bound")
        axs[1].plot(res.t, res.dx, label=res.vehicle.name, **st)
        for ax in axs:
            _mark_releases(ax, res, st)
    axs[0].set_ylabel("friction force (lb)")
    axs[1].set_ylabel(r"separation velocity $\Delta\dot x$ (ft/s)")
    axs[1].set_xlabel("time t (s)")
    axs[0].legend(loc="best", ncol=2)
    if tmax is not None:
        axs[1].set_xlim(0.0, tmax)
    return fig


def _phase_mask(res, phases: Iterable[int]) -> np.ndarray:
    return np.isin(res.phase, list(phases))


def _two_panel_histories(results: Sequence, top, bottom, ylabels, phases, style_by) -> Figure:
    """Two stacked time histories, ``top(res)`` and ``bottom(res)``, over ``phases``."""
    fig = Figure(figsize=(WIDTH, 4.2), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for i, res in enumerate(results):
        m = _phase_mask(res, phases)
        st = _style(res, style_by, i)
        lab = _label(res, style_by)
        axs[0].plot(res.t[m], top(res)[m], label=lab, **st)
        axs[1].plot(res.t[m], bottom(res)[m], label=lab, **st)
    axs[0].set_ylabel(ylabels[0])
    axs[1].set_ylabel(ylabels[1])
    axs[1].set_xlabel("time t (s)")
    axs[0].legend(loc="best")
    return fig


def phase2_rates(results: Sequence, *, phases: Sequence[int] = (2,), style_by: str = "case") -> Figure:
    """Lateral rates of the upper and lower stage (deg/s) over the given phases."""
    return _two_panel_histories(
        results, lambda r: r.upper_lateral_rate * DEG, lambda r: r.lower_lateral_rate * DEG,
        ("upper stage\n$(q_1^2+r_1^2)^{1/2}$ (deg/s)", "lower stage\n$(q_2^2+r_2^2)^{1/2}$ (deg/s)"),
        phases, style_by)


def phase2_angles(results: Sequence, *, phases: Sequence[int] = (2,), style_by: str = "case") -> Figure:
    """Relative angle between the centerlines and Eq. (60) coning angle, deg."""
    return _two_panel_histories(
        results, lambda r: r.relative_angle * DEG, lambda r: r.coning_angle * DEG,
        ("relative angle (deg)", "coning angle, Eq. (60) (deg)"), phases, style_by)


def rear_shoe_force(results: Sequence, *, phases: Sequence[int] = (2,), style_by: str = "case") -> Figure:
    """Rear-shoe force (f1, g1 and magnitude, lb) and tip-off moment (ft lb)."""
    return _two_panel_histories(
        results, lambda r: np.hypot(r.f1, r.g1), lambda r: r.tipoff_moment,
        ("rear-shoe force\n$(f_1^2+g_1^2)^{1/2}$ (lb)", "tip-off moment (ft lb)"), phases, style_by)


def lines(x, ys: Mapping[str, np.ndarray], *, xlabel: str, ylabel: str,
          title: str | None = None, styles: Mapping[str, dict] | None = None,
          hlines: Mapping[str, float] | None = None, vlines: Mapping[str, float] | None = None,
          logy: bool = False, ylim=None, xlim=None, size=(WIDTH, 3.2), markers: bool = False,
          ax_fig: tuple | None = None) -> Figure:
    """Several curves y(x) on one axis; ``hlines``/``vlines`` are labelled references."""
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
        ax.plot(*(y if isinstance(y, tuple) else (x, y)),
                label=name, **kw)
    for name, yv in (hlines or {}).items():
        ax.axhline(yv, color="0.3", lw=0.9, ls="--")
        ax.annotate(name, (0.01, yv), xycoords=("axes fraction", "data"), fontsize=7.5,
                    va="bottom", color="0.2")
    for name, xv in (vlines or {}).items():
        ax.axvline(xv, color="0.3", lw=0.9, ls=":")
        ax.annotate(name, (xv, 0.02), xycoords=("data", "axes fraction"), fontsize=7.5,
                    rotation=90, va="bottom", ha="right", color="0.2")
    if logy:
        ax.set_yscale("log")
    if ylim is not None:
        ax.set_ylim(*ylim)
    if xlim is not None:
        ax.set_xlim(*xlim)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    if ys:
        ax.legend(loc="best")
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
                   marks: Mapping[str, float] | None = None) -> Figure:
    """Left: the initial-rate points (q0, r0) coloured by the first value set.
    Right: each value set against the phase angle on the circle (deg)."""
    fig = Figure(figsize=(WIDTH, 3.3), layout="constrained")
    ax0, ax1 = fig.subplots(1, 2, width_ratios=[1.0, 1.5])
    first = next(iter(values.values()))
    sc = ax0.scatter(np.asarray(q0) * DEG, np.asarray(r0) * DEG, c=first, s=18, cmap="viridis")
    cb = fig.colorbar(sc, ax=ax0)
    cb.set_label(value_label, fontsize=7.5)
    ax0.set_aspect("equal", adjustable="datalim")
    ax0.set_xlabel("$q_0$ (deg/s)")
    ax0.set_ylabel("$r_0$ (deg/s)")
    ax0.set_title("Eq. (63) initial rates")
    for name, y in values.items():
        st = MODEL_STYLE.get(name, {})
        ax1.plot(phase_deg, y, label=name, **st)
    for name, ph in (marks or {}).items():
        ax1.axvline(ph, color="0.4", lw=0.8, ls=":")
        ax1.annotate(name, (ph, 0.02), xycoords=("data", "axes fraction"), rotation=90,
                     xytext=(2, 0), textcoords="offset points", fontsize=7.5, ha="left",
                     va="bottom", color="0.2")
    ax1.set_xlabel("phase angle on the Eq. (63) circle (deg)")
    ax1.set_ylabel(value_label)
    ax1.set_xlim(0, 360)
    ax1.set_xticks(range(0, 361, 60))
    ax1.legend(loc="best")
    return fig


def pitch_inertia(results: Sequence, inertia: Mapping[str, np.ndarray]) -> Figure:
    """Pitch inertia of the combined body (slug ft^2) and rail station l3 (ft)
    against time; ``inertia`` maps a result's vehicle name to its I_yyT history."""
    fig = Figure(figsize=(WIDTH, 3.6), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for i, res in enumerate(results):
        st = _style(res, "case", i)
        if res.vehicle.name in inertia:
            axs[0].plot(res.t, inertia[res.vehicle.name], label=res.vehicle.name, **st)
        axs[1].plot(res.t, res.l3, label=res.vehicle.name, **st)
    axs[0].set_ylabel("pitch inertia\n$I_{yyT}$ (slug ft$^2$)")
    axs[1].set_ylabel("rear-shoe rail\nstation $l_3$ (ft)")
    axs[1].set_xlabel("time t (s)")
    axs[0].legend(loc="best")
    return fig


def heatmap_pair(x, y, z_left, z_right, *, xlabel: str, ylabel: str, zlabels: tuple[str, str],
                 contour_z=None, contour_levels: Sequence[float] | None = None,
                 contour_label: str | None = None,
                 points: Mapping[str, tuple] | None = None) -> Figure:
    """Two colour maps side by side over the same grid; optional contour lines
    of a third field ``contour_z`` drawn on both."""
    fig = Figure(figsize=(WIDTH, 3.3), layout="constrained")
    axs = fig.subplots(1, 2, sharey=True)
    for ax, z, zl in zip(axs, (z_left, z_right), zlabels):
        z = np.asarray(z, dtype=float)
        mesh = ax.pcolormesh(np.asarray(x), np.asarray(y), z, shading="gouraud", cmap="viridis")
        cb = fig.colorbar(mesh, ax=ax, shrink=0.95)
        cb.set_label(zl, fontsize=7.5)
        if contour_z is not None and contour_levels:
            cs = ax.contour(np.asarray(x), np.asarray(y), np.asarray(contour_z, dtype=float),
                            levels=list(contour_levels), colors="w", linewidths=0.8)
            ax.clabel(cs, fmt="%g deg", fontsize=6.5)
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
    """Panels sharing an x axis; each panel is ``({label: y}, ylabel)``."""
    n = len(panels)
    fig = Figure(figsize=(WIDTH, 1.8 * n + 0.4), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for ax, (series, ylabel) in zip(axs, panels):
        for j, (name, y) in enumerate(series.items()):
            ax.plot(x, y, label=name, marker="o" if markers else None, ms=3,
                    ls=["-", "--", "-.", ":"][j % 4])
        for name, xv in (vlines or {}).items():
            ax.axvline(xv, color="0.3", lw=0.9, ls=":")
        ax.set_ylabel(ylabel)
        ax.legend(loc="best")
    axs[-1].set_xlabel(xlabel)
    return fig


def explorer(run, *, spacing: tuple, spin: tuple):
    """ipywidgets sliders for shoe spacing (ft) and spin (rad/s) that redraw
    :func:`fig2` for ``run(spacing, spin) -> SeparationResult`` (JupyterLab).

    ``spacing`` and ``spin`` are ``(min, max, step, value)``.
    """
    import ipywidgets as widgets
    from IPython.display import display

    s_lo, s_hi, s_step, s_val = spacing
    p_lo, p_hi, p_step, p_val = spin
    w_s = widgets.FloatSlider(value=s_val, min=s_lo, max=s_hi, step=s_step,
                              description="spacing (ft)", continuous_update=False,
                              readout_format=".2f")
    w_p = widgets.FloatSlider(value=p_val, min=p_lo, max=p_hi, step=p_step,
                              description="spin (rad/s)", continuous_update=False,
                              readout_format=".1f")
    out = widgets.Output()

    def redraw(change=None):
        res = run(w_s.value, w_p.value)
        s = res.summary()
        with out:
            out.clear_output(wait=True)
            show(fig2([res], title=f"spacing {w_s.value:.2f} ft, spin {w_p.value:.1f} rad/s"),
                 f"roll between releases {s['roll_between_releases_deg']:.0f} deg; lateral rate "
                 f"at rear release {s['upper_lateral_rate_at_rear_release_deg_s']:.2f} deg/s; "
                 f"coning angle {s['coning_angle_at_rear_release_deg']:.2f} deg.")

    w_s.observe(redraw, names="value")
    w_p.observe(redraw, names="value")
    display(widgets.VBox([widgets.HBox([w_s, w_p]), out]))
    redraw()
    return w_s, w_p


def reference_panels(x, panels: Sequence[Mapping], *, xlabel: str,
                     vlines: Mapping[str, float] | None = None) -> Figure:
    """Panels of curves against ``x`` with an optional reference band.

    Each panel is a mapping with ``series`` ({label: y}, where a 2-D ``y`` of
    shape (len(x), k) draws k curves labelled ``label``, column j as
    ``label j+1``), ``ylabel``, optional ``band`` = (value, half_width, label)
    drawn as a grey band, optional ``logy`` and ``styles`` ({label: kwargs}).
    """
    n = len(panels)
    fig = Figure(figsize=(WIDTH, 1.75 * n + 0.5), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    ls_cycle = ["-", "--", "-.", ":"]
    for ax, panel in zip(axs, panels):
        styles = panel.get("styles", {})
        for name, y in panel["series"].items():
            y = np.asarray(y, dtype=float)
            st = dict(styles.get(name, {}))
            if y.ndim == 2:
                for j in range(y.shape[1]):
                    kw = dict(st)
                    kw.setdefault("ls", ls_cycle[j % 4])
                    ax.plot(x, y[:, j], label=f"{name} {panel.get('column_prefix', 'case')} {j + 1}", **kw)
            else:
                ax.plot(x, y, label=name, **st)
        band = panel.get("band")
        if band is not None:
            value, half, label = band
            ax.axhspan(value - half, value + half, color="0.85", zorder=0, label=label)
            ax.axhline(value, color="0.45", lw=0.8, zorder=0)
        for name, xv in (vlines or {}).items():
            ax.axvline(xv, color="0.3", lw=0.9, ls=":")
            ax.annotate(name, (xv, 0.03), xycoords=("data", "axes fraction"), rotation=90,
                        fontsize=7.5, ha="right", va="bottom", color="0.2")
        if panel.get("logy"):
            ax.set_yscale("log")
        ax.set_ylabel(panel["ylabel"])
        ax.legend(loc="best", fontsize=6.5, ncol=panel.get("ncol", 2))
    axs[-1].set_xlabel(xlabel)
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
    kinetic energy E and E + friction work W (ft lb, relative to E(0)), and the
    change of the angular-momentum vector |H(t) - H(0)| / |H(0)|."""
    fig = Figure(figsize=(WIDTH, 5.0), layout="constrained")
    axs = fig.subplots(3, 1, sharex=True)
    for i, (res, lab) in enumerate(zip(results, labels)):
        st = list(CASE_STYLE.values())[i % 3]
        e0 = res.energy[0]
        axs[0].plot(res.t, res.energy - e0, label=f"{lab}: $E - E_0$", **st)
        axs[0].plot(res.t, -res.friction_work, color=st["color"], lw=0.8, ls=":",
                    label=f"{lab}: $-W$ (friction work)")
        axs[1].plot(res.t, (res.energy + res.friction_work - e0) / abs(e0), label=lab, **st)
        h = np.asarray(res.angular_momentum)
        axs[2].plot(res.t, np.linalg.norm(h - h[0], axis=1) / np.linalg.norm(h[0]), label=lab, **st)
        for ax in axs:
            _mark_releases(ax, res, st)
    axs[0].set_ylabel("energy change\n(ft lb)")
    axs[1].set_ylabel("$(E + W - E_0)/E_0$\n(-)")
    axs[2].set_ylabel("$|H - H_0|/|H_0|$\n(-)")
    axs[2].set_xlabel("time t (s)")
    for ax in axs:
        ax.legend(loc="best", fontsize=7)
    return fig


def scatter(x, y, c, *, xlabel: str, ylabel: str, clabel: str,
            overlay: Mapping[str, tuple] | None = None,
            vlines: Mapping[str, float] | None = None) -> Figure:
    """Points (x, y) coloured by ``c``, with optional labelled curves ``{label: (x, y)}``."""
    fig = Figure(figsize=(WIDTH, 3.4), layout="constrained")
    ax = fig.subplots()
    sc = ax.scatter(np.asarray(x), np.asarray(y), c=np.asarray(c), s=5, cmap="viridis",
                    alpha=0.8, linewidths=0)
    cb = fig.colorbar(sc, ax=ax)
    cb.set_label(clabel)
    for name, (ox, oy) in (overlay or {}).items():
        ax.plot(ox, oy, color="k", lw=1.4, label=name)
    for name, xv in (vlines or {}).items():
        ax.axvline(xv, color="0.3", lw=0.9, ls=":")
        ax.annotate(name, (xv, 0.98), xycoords=("data", "axes fraction"), rotation=90,
                    fontsize=7.5, ha="right", va="top", color="0.2")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if overlay:
        ax.legend(loc="upper right")
    return fig
