"""Presentation helpers for the workbook notebooks and the report (physics-free).

Everything here takes :class:`~stagesep_core.runs.result.SeparationResult` objects,
vehicles or plain arrays and returns matplotlib figures or Markdown text.  No
equation of motion, force or derived physical quantity is computed here: the
histories come from the result objects, and this module only converts units
(rad -> deg) and draws.

Figures are built with :class:`matplotlib.figure.Figure` (no pyplot state), so
they never pop up twice in a notebook and render the same under any backend.
:func:`show` writes them as PNG with fixed DPI and without the "Software"
metadata, which keeps the report byte-reproducible.

Captions are numbered per kernel session ("Figure 1.", "Table 1.", ...); the
report build renumbers them across the merged document and replaces the
references ``{fig:NAME}`` / ``{tab:NAME}`` in the text by the numbers of the
figures and tables shown with ``label="NAME"``.

Units: ``setup(units="SI")`` makes every figure and table of the session show
forces in N, moments in N m, lengths in m, speeds in m/s (:mod:`.units`);
the default is US customary, as the paper.
"""

from __future__ import annotations

import io
import math
import re
from typing import Iterable, Mapping, Sequence

import matplotlib as mpl
import numpy as np
from IPython.display import Image, Markdown, display
from matplotlib.figure import Figure

from ..inputs import units as _units
from ..inputs.outputs import HEADLINE_KEYS, OUTPUTS
from ..models.table import MODELS
from ..studies.workbook.findings import to_json

__all__ = [
    "DEG",
    "span_text",
    "phase_slice",
    "summary_table",
    "fig2_limits",
    "setup",
    "show",
    "table",
    "markdown",
    "reset_numbering",
    "vehicle_table",
    "fig2",
    "fig2_panels",
    "phase1_rates",
    "shoe_forces",
    "friction_and_dx",
    "phase2_rates",
    "phase2_angles",
    "rear_shoe_force",
    "phase2_histories",
    "history_panels",
    "unit",
    "cv",
    "findings",
    "headline",
    "headline_unit",
    "mark_x",
    "mark_x_stacked",
]

#: degrees per radian (unit conversion only)
DEG = 180.0 / math.pi

#: PNG resolution of notebook/report figures, dots per inch.
DPI = 120

#: Width of the standard full-width figure, inch.
WIDTH = 7.0

_counters = {"Figure": 0, "Table": 0}

#: Unit system of the session's figures and tables ("US" or "SI"), set by setup().
_state = {"units": "US"}

# Colours and line styles per case / model, stable across all figures.
CASE_STYLE = {
    1: dict(color="#1f77b4", ls="-"),
    2: dict(color="#d62728", ls="--"),
    3: dict(color="#2ca02c", ls="-."),
}
# exact is drawn wide and pale, corrected dashed on top: where they agree both stay visible.
# One style per model, in the model table's order (models/table.py: MODELS).
MODEL_STYLE = dict(zip(MODELS, (dict(color="#1f77b4", ls="-", lw=2.8, alpha=0.55),
                                dict(color="#d62728", ls="-."),
                                dict(color="#2ca02c", ls="--", lw=1.3))))
PHASE_SHADE = {2: "#f2f2f2"}


def setup(units: str = "US") -> None:
    """Set matplotlib style for the workbook (fonts, grid, sizes) and the units
    ("US" or "SI") of every figure and table that follows.

    Only rcParams and the unit choice; call once at the top of a notebook.
    """
    _state["units"] = _units.check_system(units)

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


def session_units() -> str:
    """The session's units, "US" or "SI" (set by :func:`setup`)."""
    return _state["units"]


def unit(quantity: str) -> str:
    """Unit of ``quantity`` in the session's units, as label text (``slug ft$^2$``)."""
    return _units.unit(quantity, _state["units"]).replace("^2", "$^2$")


def cv(values, quantity: str):
    """Core values (slug, ft, s, lb) of ``quantity`` in the session's units."""
    return _units.to_display(values, quantity, _state["units"])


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


def _label_md(kind: str, label: str | None) -> dict:
    return {"stagesep": {"label": f"{kind}:{label}"}} if label else {}


def show(fig: Figure, caption: str, label: str | None = None) -> None:
    """Display ``fig`` as a PNG with a numbered caption below it.

    ``label`` names the figure for references ``{fig:label}`` in the text.
    """
    n = _next("Figure")
    display(Image(data=png_bytes(fig), format="png"))
    display(Markdown(f"**Figure {n}.** {caption}"), metadata=_label_md("fig", label))


#: MIME type of the machine-readable findings a notebook hands to the report build.
FINDINGS_MIME = "application/vnd.stagesep.findings+json"


def findings(record) -> None:
    """Hand a chapter's typed findings record (:mod:`stagesep_core.studies.workbook.findings`)
    to the report's summary and conclusions (not shown in the report)."""
    doc = to_json(record)
    display({FINDINGS_MIME: doc, "text/plain": f"[findings {doc['section']}: "
             f"{', '.join(doc['data'])}]"}, raw=True)


def markdown(text: str) -> None:
    """Display Markdown text (used for generated prose such as findings)."""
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
    rule = [(":" + "-" * (w - 1) + ":") if a == "c" else
            ("-" * (w - 1) + ":" if a == "r" else ":" + "-" * (w - 1))
            for a, w in zip(align, _column_widths(head, body, align))]
    lines_ = [f"**Table {number}.** {caption}" if number is not None else caption, "",
              "| " + " | ".join(head) + " |",
              "| " + " | ".join(rule) + " |"]
    lines_ += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines_) + "\n"


#: Characters of table text that fit the report's line (A4, 11 pt, pandoc's relative widths).
TABLE_BUDGET = 88


def _column_widths(head, body, align) -> list[int]:
    """Dash counts of the Markdown rule: pandoc gives columns widths in their
    proportion.  Cells never wrap (number columns, and the first column
    while it fits); headers wrap at their words; when the natural widths do
    not fit the line, the widest text columns after the first give way."""
    ncol = len(head)
    cells = [max([_visible_len(r[j]) for r in body] or [1]) for j in range(ncol)]
    words = [max(_visible_len(w) for w in re.split(r"\s+", head[j]) or [""]) for j in range(ncol)]
    width = [max(3, c, w) + 1 for c, w in zip(cells, words)]
    text_cols = [j for j in range(1, ncol) if align[j] == "l"] or ([0] if align[0] == "l" else [])
    while sum(width) > TABLE_BUDGET and text_cols:
        j = max(text_cols, key=lambda k: width[k])
        floor = max(12, words[j] + 1)
        if width[j] <= floor:
            text_cols.remove(j)
            continue
        width[j] = max(floor, width[j] - (sum(width) - TABLE_BUDGET))
    return width


def _visible_len(text: str) -> int:
    """Rough printed width of a cell (math and markup count less than their source)."""
    t = re.sub(r"\$([^$]*)\$", lambda m: "x" * max(1, len(re.sub(r"\\[a-zA-Z]+|[{}^_]", "", m.group(1)))), text)
    return len(t.replace("`", "").replace("**", ""))


def table(headers: Sequence[str], rows: Iterable[Sequence], caption: str,
          align: str | None = None, label: str | None = None) -> None:
    """Display a numbered Markdown table (see :func:`table_markdown`); ``label``
    names it for references ``{tab:label}``."""
    display(Markdown(table_markdown(headers, rows, caption, align, number=_next("Table"))),
            metadata=_label_md("tab", label))


def vehicle_table(v, caption: str, number: int | None = 1, *, units: str = "US",
                  scanner_rows: bool = False) -> str:
    """Markdown table of a vehicle's data, in the paper's symbols, in ``units``.

    ``scanner_rows`` adds the paper's Eq. (63) circle of initial rates (Scanner).
    """
    up, lo, g, c = v.upper, v.lower, v.guide, v.conditions

    def val(x, q, spec):
        return fmt(_units.to_display(x, q, units), spec)

    def u(q):
        return _units.unit(q, units).replace("^2", "$^2$")

    rows = [
        ("upper-stage mass", "$m_1$", val(up.mass, "mass", ".4g"), u("mass")),
        ("lower-stage mass", "$m_2$", val(lo.mass, "mass", ".4g"), u("mass")),
        ("reduced mass $m_1 m_2/(m_1+m_2)$", "$m_{1,2}$", val(v.reduced_mass, "mass", ".4g"),
         u("mass")),
        ("upper-stage roll inertia", "$I_{xx1}$", val(up.ixx, "inertia", ".4g"), u("inertia")),
        ("lower-stage roll inertia", "$I_{xx2}$", val(lo.ixx, "inertia", ".4g"), u("inertia")),
        ("upper-stage pitch (= yaw) inertia", "$I_{yy1}$", val(up.iyy, "inertia", ".4g"),
         u("inertia")),
        ("lower-stage pitch (= yaw) inertia", "$I_{yy2}$", val(lo.iyy, "inertia", ".4g"),
         u("inertia")),
        ("lower-stage product of inertia", "$I_{xz2}$", val(lo.ixz, "inertia", ".4g"),
         u("inertia")),
        ("upper c.g. to rear shoe", "$l_1$", val(g.l1, "length", ".4g"), u("length")),
        ("upper c.g. to front shoe", "$l_2$", val(g.l2, "length", ".4g"), u("length")),
        ("shoe spacing", "$l_1 - l_2$", val(g.shoe_spacing, "length", ".4g"), u("length")),
        ("lower c.g. to rear-shoe rail point, $t=0$", "$l_{30}$", val(g.l30, "length", ".4g"),
         u("length")),
        ("rail travel until the front shoes come free", "--", val(g.phase1_travel, "length", ".3g"),
         u("length")),
        ("spin rate", "$p_0$", fmt(c.spin, ".4g"), "rad/s"),
        ("initial pitch and yaw rates", "$q_0, r_0$", f"{fmt(c.q0, '.4g')}, {fmt(c.r0, '.4g')}",
         "rad/s"),
        ("forward speed of the upper stage", "$u_1$", val(c.u1, "speed", ".4g"), u("speed")),
        ("initial separation velocity", r"$\Delta\dot x_0$", val(c.dx0, "speed", ".3g"),
         u("speed")),
        ("sliding-friction coefficient", r"$\mu$", fmt(c.mu, ".3g"), "--"),
    ]
    if scanner_rows:
        rows[14] = (r"initial rates: the Eq. (63) circle $q_0^2 + (r_0 - 0.0285)^2 = "
                    r"24.5\times10^{-4}$", "$q_0, r_0$", "radius 0.0495", "rad/s")
    return table_markdown(["quantity", "symbol", "value", "unit"], rows, caption,
                          align="llrl", number=number)


# --------------------------------------------------------------------------
# result helpers (selection and formatting only)
# --------------------------------------------------------------------------
def phase_slice(res, *phases: int):
    """A copy of ``res`` with only the samples of the given phase numbers."""
    return res.select(*phases)


#: Display format and table label of each headline number (the outputs registry).
HEADLINE_FORMATS = {o.key: o.fmt for o in OUTPUTS}
HEADLINE_LABELS = {o.key: o.table for o in OUTPUTS}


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
    if "e+" in text and abs(value) < 1e7:   # "1.32e+03" in a numeric column: 1320
        text = format(float(text), ("+" if spec.startswith("+") else "") + ".0f")
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]  # no "-0.00"
    return text


def span_text(values, spec: str = ".2f") -> str:
    """``"1.30 to 1.42"``, or one number when they agree to ``spec`` (``"1.30"``)."""
    lo, hi = format(min(values), spec), format(max(values), spec)
    return lo if lo == hi else f"{lo} to {hi}"


def headline(summary: Mapping, key: str) -> str:
    """A headline number of ``summary`` in the session's units, in its table format."""
    return fmt(_units.headline_value(key, summary[key], _state["units"]),
               HEADLINE_FORMATS.get(key, ".4g"))


def headline_unit(key: str) -> str:
    """Unit of a headline key in the session's units."""
    return _units.headline_unit(key, _state["units"])


def decade_bound(x: float) -> str:
    """``"< 1e-10"``: the smallest power of ten above ``|x|`` (stable across machines
    for round-off-sized numbers, unlike their digits)."""
    x = abs(float(x))
    if x == 0.0:
        return "0"
    return f"< 1e{math.floor(math.log10(x)) + 1:+03d}"


def summary_table(results: Sequence, labels: Sequence[str], caption: str,
                  keys: Sequence[str] | None = None, label: str | None = None) -> None:
    """Numbered table of headline numbers: one row per key, one column per result,
    in the session's units (the unit in every row)."""
    sums = [r.summary() if hasattr(r, "summary") else r for r in results]
    if keys is None:     # every key, less those no result gives (clearance without geometry)
        keys = [k for k in HEADLINE_KEYS if any(s[k] == s[k] for s in sums)]
    keys = list(keys)
    rows = [[HEADLINE_LABELS[k], headline_unit(k)] + [headline(s, k) for s in sums] for k in keys]
    table(["quantity", "unit"] + list(labels), rows, caption, align="ll" + "r" * len(sums),
          label=label)


# --------------------------------------------------------------------------
# figure helpers
# --------------------------------------------------------------------------
def label_of(res, label_by: str) -> str:
    """Legend text: the case and the model (every legend names its model)."""
    if label_by == "model":
        return res.model
    return f"{res.vehicle.name} ({res.model})"


def style_of(res, key, i: int) -> dict:
    if key == "model":
        return dict(MODEL_STYLE.get(res.model, {}))
    styles = list(CASE_STYLE.values())
    return dict(styles[i % len(styles)])


def mark_release_times(ax, res, style: dict | None = None) -> None:
    kw = dict(color="0.55", lw=0.8, ls=":")
    if style and "color" in style:
        kw["color"] = style["color"]
    for t in (res.t_front_release, res.t_rear_release):
        if t is not None and np.isfinite(t) and res.t[0] <= t <= res.t[-1]:
            ax.axvline(t, **kw)


def mark_x(ax, marks: Mapping[str, float] | None) -> None:
    """Labelled vertical reference lines; the labels sit above the axes, off the data
    (staggered when two lines are close)."""
    if not marks:
        return
    lo, hi = ax.get_xlim()
    span = (hi - lo) or 1.0
    last, level = None, 0
    for name, xv in sorted(marks.items(), key=lambda kv: kv[1]):
        ax.axvline(xv, color="0.3", lw=0.9, ls=":")
        level = 1 - level if last is not None and abs(xv - last) < 0.12 * span else 0
        ax.annotate(name, (xv, 1.0), xycoords=("data", "axes fraction"),
                    xytext=(0, 2 + 9 * level), textcoords="offset points", fontsize=7.5,
                    ha="center", va="bottom", color="0.2", annotation_clip=False)
        last = xv


def mark_x_stacked(axs, marks: Mapping[str, float] | None) -> None:
    """:func:`mark_x` on the top axes of a stack sharing x, the same lines unlabelled below."""
    mark_x(axs[0], marks)
    for ax in axs[1:]:
        for xv in (marks or {}).values():
            ax.axvline(xv, color="0.3", lw=0.9, ls=":")


def legend_below(fig, axs, ncol: int = 3) -> None:
    """One legend for the figure, below the axes (never over a curve)."""
    handles, labels = [], []
    for ax in np.atleast_1d(axs):
        for h, lab in zip(*ax.get_legend_handles_labels()):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=min(ncol, len(labels)),
                   frameon=False)


def history_panels(results: Sequence, panels: Sequence[tuple], *, labels: Sequence[str] | None = None,
                   style_by: str = "case", title: str | None = None, tmax: float | None = None,
                   ylims: Sequence | None = None, height_per_panel: float = 2.0,
                   mark_releases: bool = True) -> Figure:
    """Stacked time histories, one legend below them.

    ``panels`` is a list of ``(getter, ylabel)`` where ``getter(res)`` returns
    an array on ``res.t`` (already in display units) or a list of
    ``(array, sublabel)`` pairs for several curves in one panel.
    """
    n = len(panels)
    fig = Figure(figsize=(WIDTH, height_per_panel * n + 0.7), layout="constrained")
    axs = np.atleast_1d(fig.subplots(n, 1, sharex=True))
    for i, res in enumerate(results):
        st = style_of(res, style_by, i)
        lab = labels[i] if labels is not None else label_of(res, style_by)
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
                mark_release_times(ax, res, st if len(results) > 1 else None)
    if tmax is not None:
        axs[-1].set_xlim(0.0, tmax)
    if ylims is not None:
        for ax, yl in zip(axs, ylims):
            if yl is not None:
                ax.set_ylim(*yl)
    axs[-1].set_xlabel("time t (s)")
    legend_below(fig, axs[:1])
    if title:
        axs[0].set_title(title)
    return fig


def fig2(results: Sequence, *, title: str | None = None, tmax: float | None = None,
         ylims: Sequence | None = None, style_by: str = "case") -> Figure:
    """Fig. 2 of the paper: upper-stage lateral rate (deg/s), relative angle
    between the centerlines (deg) and friction force against time (s).

    Pass the same ``tmax`` and ``ylims`` to two calls to get equal scales.
    Dotted verticals: front- and rear-shoe release of each case.
    """
    return history_panels(results, fig2_panels(), title=title, tmax=tmax, ylims=ylims,
                          style_by=style_by, height_per_panel=1.45)


def fig2_panels() -> list[tuple]:
    """The three panels of :func:`fig2`: ``(getter, ylabel)``."""
    return [(lambda r: r.upper_lateral_rate * DEG, "upper lateral rate\n$(q_1^2+r_1^2)^{1/2}$ (deg/s)"),
            (lambda r: r.relative_angle * DEG, "relative angle (deg)"),
            (lambda r: cv(r.friction, "force"), f"friction force ({unit('force')})")]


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
               lambda r: cv(r.friction, "force")]
    tmax = max(float(r.t[-1]) for rs in result_sets for r in rs)
    return tmax, common_limits(*result_sets, getters=getters)


def phase1_rates(results: Sequence, *, tmax: float | None = None) -> Figure:
    """Phase-1 pitch and yaw rates q, r (deg/s) of the combined body."""
    panels = [
        (lambda r: r.q1 * DEG, "pitch rate q (deg/s)"),
        (lambda r: r.r1 * DEG, "yaw rate r (deg/s)"),
        (lambda r: r.upper_lateral_rate * DEG, "lateral rate\n$(q^2+r^2)^{1/2}$ (deg/s)"),
    ]
    return history_panels(results, panels, tmax=tmax, height_per_panel=1.45)


def shoe_forces(res, *, phase: int | None = None) -> Figure:
    """The four shoe forces f1, f2 (pitch plane) and g1, g2 (yaw plane); legend below."""
    mask = np.ones_like(res.t, dtype=bool) if phase is None else (res.phase == phase)
    fig = Figure(figsize=(WIDTH, 3.4), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    t = res.t[mask]
    f = unit("force")
    axs[0].plot(t, cv(res.f1[mask], "force"), label="$f_1, g_1$ (rear shoe)", color="#1f77b4")
    axs[0].plot(t, cv(res.f2[mask], "force"), label="$f_2, g_2$ (front shoe)", color="#ff7f0e",
                ls="--")
    axs[0].set_ylabel(f"pitch plane\n$f_1, f_2$ ({f})")
    axs[1].plot(t, cv(res.g1[mask], "force"), color="#1f77b4")
    axs[1].plot(t, cv(res.g2[mask], "force"), color="#ff7f0e", ls="--")
    axs[1].set_ylabel(f"yaw plane\n$g_1, g_2$ ({f})")
    axs[1].set_xlabel("time t (s)")
    for ax in axs:
        mark_release_times(ax, res)
    axs[0].set_title(f"{res.vehicle.name}, model {res.model}")
    legend_below(fig, axs[:1], ncol=2)
    return fig


def friction_and_dx(results: Sequence, *, bound: Mapping | None = None,
                    tmax: float | None = None) -> Figure:
    """Friction force and separation velocity against time.

    ``bound`` maps a result's vehicle name to an array on its time base drawn
    thin in the friction panel (e.g. the Eq. 28 maximum-friction bound).
    """
    fig = Figure(figsize=(WIDTH, 3.9), layout="constrained")
    axs = fig.subplots(2, 1, sharex=True)
    for i, res in enumerate(results):
        st = style_of(res, "case", i)
        lab = label_of(res, "case")
        axs[0].plot(res.t, cv(res.friction, "force"), label=lab, **st)
        if bound and res.vehicle.name in bound:
            axs[0].plot(res.t, cv(bound[res.vehicle.name], "force"), color=st["color"], lw=0.7,
                        alpha=0.6, label=f"{lab}: Eq. (28) bound")
        axs[1].plot(res.t, cv(res.dx, "speed"), label=lab, **st)
        for ax in axs:
            mark_release_times(ax, res, st)
    axs[0].set_ylabel(f"friction force ({unit('force')})")
    axs[1].set_ylabel("separation velocity\n" + rf"$\Delta\dot x$ ({unit('speed')})")
    axs[1].set_xlabel("time t (s)")
    legend_below(fig, axs[:1], ncol=2)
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
        st = style_of(res, style_by, i)
        lab = label_of(res, style_by)
        axs[0].plot(res.t[m], top(res)[m], label=lab, **st)
        axs[1].plot(res.t[m], bottom(res)[m], label=lab, **st)
    axs[0].set_ylabel(ylabels[0])
    axs[1].set_ylabel(ylabels[1])
    axs[1].set_xlabel("time t (s)")
    legend_below(fig, axs[:1])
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
        ("relative angle (deg)", "coning angle, Eq. (60)\n(deg)"), phases, style_by)


def rear_shoe_force(results: Sequence, *, phases: Sequence[int] = (2,), style_by: str = "case") -> Figure:
    """Rear-shoe force magnitude and tip-off moment (Eq. 61)."""
    return _two_panel_histories(
        results, lambda r: cv(np.hypot(r.f1, r.g1), "force"),
        lambda r: cv(r.tipoff_moment, "moment"),
        (f"rear-shoe force\n$(f_1^2+g_1^2)^{{1/2}}$ ({unit('force')})",
         f"tip-off moment ({unit('moment')})"), phases, style_by)


def phase2_histories(results: Sequence, *, phases: Sequence[int] = (2,),
                     style_by: str = "case") -> Figure:
    """The phase-2 histories of :func:`phase2_rates`, :func:`phase2_angles` and
    :func:`rear_shoe_force` in one figure (three rows of two panels, one legend): a
    third of the page the three take apart, so in print it stays beside its text."""
    panels = [(lambda r: r.upper_lateral_rate * DEG, "upper stage\n$(q_1^2+r_1^2)^{1/2}$ (deg/s)"),
              (lambda r: r.lower_lateral_rate * DEG, "lower stage\n$(q_2^2+r_2^2)^{1/2}$ (deg/s)"),
              (lambda r: r.relative_angle * DEG, "relative angle (deg)"),
              (lambda r: r.coning_angle * DEG, "coning angle,\nEq. (60) (deg)"),
              (lambda r: cv(np.hypot(r.f1, r.g1), "force"),
               f"rear-shoe force\n$(f_1^2+g_1^2)^{{1/2}}$ ({unit('force')})"),
              (lambda r: cv(r.tipoff_moment, "moment"), f"tip-off moment ({unit('moment')})")]
    fig = Figure(figsize=(WIDTH, 4.8), layout="constrained")
    axs = fig.subplots(3, 2, sharex=True).ravel()
    for i, res in enumerate(results):
        m = _phase_mask(res, phases)
        st, lab = style_of(res, style_by, i), label_of(res, style_by)
        for ax, (get, _) in zip(axs, panels):
            ax.plot(res.t[m], get(res)[m], label=lab, **st)
    for ax, (_, ylabel) in zip(axs, panels):
        ax.set_ylabel(ylabel)
    for ax in axs[-2:]:
        ax.set_xlabel("time t (s)")
    legend_below(fig, axs[:1])
    return fig


# Figures of scans, maps and checks (kept in their own module, re-exported here).
