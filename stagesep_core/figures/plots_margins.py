"""Figures and tables of the dispersion and margin study (notebook 05); physics-free.

Inputs are Monte Carlo tables (:class:`~stagesep_core.studies.montecarlo.MonteCarloResult`),
verdicts (:class:`~stagesep_core.studies.verdict.Verdict`), contribution analyses
(:mod:`stagesep_core.studies.contributions`) and robust-tuning tables
(:class:`~stagesep_core.studies.design.RobustTuning`); this module only draws and formats.
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from ..studies.sampling import SLOT_TABLE
from ..models.headline import HEADLINE_UNITS
from ..inputs.outputs import OUTPUTS
from .plots_base import WIDTH, cv, fmt, legend_below, unit

__all__ = ["distributions", "contributions_chart", "robust_tuning_chart", "verdict_rows",
           "short_label"]

#: Short labels of the outputs the study shows (the outputs registry).
SHORT = {o.key: o.chart for o in OUTPUTS}


#: Labels of the Monte Carlo input columns (from the dispersion-slot table).
INPUT_LABELS = {r.column: r.label for r in SLOT_TABLE}


def short_label(key: str, units: str = "US") -> str:
    """A short label with its unit (in ``units``), for axes."""
    from ..inputs.units import HEADLINE_QUANTITY, headline_unit

    label = SHORT.get(key) or HEADLINE_UNITS.get(key, (key, ""))[0]
    unit = (headline_unit(key, units) if key in HEADLINE_QUANTITY
            else HEADLINE_UNITS.get(key, ("", key.rsplit("_", 1)[-1]))[1])
    return f"{label} ({unit})"


def _factor(key: str, units: str) -> float:
    from ..inputs.units import HEADLINE_QUANTITY, factor

    return factor(HEADLINE_QUANTITY[key], units) if key in HEADLINE_QUANTITY else 1.0


def distributions(mc, keys, *, nominal=None, limits=None, bounds=None, model="exact",
                  probability=None, units: str = "US") -> Figure:
    """Histogram and exceedance fraction (log scale, the tail a bound lives in) of each
    output of ``keys`` (completed samples).

    ``nominal``, ``limits`` and ``bounds`` map a key to a value drawn as a vertical
    line (nominal: solid black; limit: red dashed; statistical bound: blue dotted);
    ``probability`` draws the exceedance level 1 − p; values are shown in ``units``.
    """
    keys = list(keys)
    ok = np.asarray(mc.status) == 0
    fig = Figure(figsize=(WIDTH, 1.5 * len(keys) + 0.5), layout="constrained")
    axes = fig.subplots(len(keys), 2, squeeze=False)
    for i, key in enumerate(keys):
        k = _factor(key, units)
        x = np.sort(mc.column(key)[ok]) * k
        ah, ac = axes[i]
        ah.hist(x, bins=40, color="#9ecae1", edgecolor="#4a7fb0", linewidth=0.4)
        ac.step(x, 1.0 - np.arange(x.size) / x.size, where="post", color="#1f77b4", lw=1.2,
                label=f"{model}, {x.size} samples")
        if probability is not None:
            ac.axhline(1.0 - probability, color="#7f7f7f", lw=0.9, ls="-.",
                       label=f"1 − p = {1.0 - probability:.3g}")
        for ax in (ah, ac):
            for src, style, name in ((nominal, dict(color="k", ls="-"), "nominal"),
                                     (limits, dict(color="#d62728", ls="--"), "limit"),
                                     (bounds, dict(color="#1f77b4", ls=":"), "bound")):
                if src and key in src and src[key] is not None and np.isfinite(src[key]):
                    ax.axvline(src[key] * k, lw=1.1, label=name, **style)
        ah.set_ylabel("samples")
        ac.set_ylabel("fraction > x")
        ac.set_yscale("log")
        ac.set_ylim(0.5 / max(x.size, 1), 1.5)
        ah.set_xlabel(short_label(key, units))
        ac.set_xlabel(short_label(key, units))
    legend_below(fig, axes[0, 1:])       # below the panels: inside one it covered the tail
    return fig


def contributions_chart(regressions: dict, keys, top: int = 6, units: str = "US") -> Figure:
    """Ranked bars of each input's share of explained variance, one panel per output."""
    keys = list(keys)
    fig = Figure(figsize=(WIDTH, 1.9 * len(keys)))
    axes = fig.subplots(len(keys), 1, squeeze=False)[:, 0]
    for ax, key in zip(axes, keys):
        reg = regressions[key]
        rows = reg.rows[:top]
        names = [INPUT_LABELS.get(r.input, r.input) for r in rows][::-1]
        shares = [100.0 * r.share for r in rows][::-1]
        colours = ["#1f77b4" if r.coefficient >= 0 else "#d62728" for r in rows][::-1]
        ax.barh(names, shares, color=colours)
        ax.set_xlim(0, 100)
        ax.set_xlabel("share of the explained variance (%)")
        ax.set_title(f"{short_label(key, units)}: R² = {reg.r2:.2f} (linear fit on {reg.n} samples; "
                     "blue raises it, red lowers it)", fontsize=8.5)
        ax.grid(axis="y", visible=False)
    fig.tight_layout(h_pad=0.8)
    return fig


def robust_tuning_chart(t, nominal_spacing: float, model: str = "exact") -> Figure:
    """Bound and median of the rate at rear release, and the relative angle, over spacing."""
    fig = Figure(figsize=(WIDTH, 4.2), layout="constrained")
    a1, a2 = fig.subplots(2, 1, sharex=True)
    pct = f"{100 * t.probability:g} % / {100 * t.confidence:g} % bound"
    x = cv(t.spacing, "length")          # the session's units
    a1.plot(x, t.rate_bound, "o-", color="#1f77b4", label=f"{pct} ({model})")
    a1.plot(x, t.rate_median, "s--", color="#7f7f7f", ms=3.5, label=f"median ({model})")
    a2.plot(x, t.angle_bound, "o-", color="#2ca02c", label=pct)
    a2.plot(x, t.angle_median, "s--", color="#7f7f7f", ms=3.5, label="median")
    for ax in (a1, a2):
        ax.axvline(cv(nominal_spacing, "length"), color="k", lw=0.9, ls=":")
        ax.axvline(cv(t.best_spacing, "length"), color="#d62728", lw=0.9, ls="-.")
    a1.set_ylabel("upper lateral rate at\nrear release (deg/s)")
    a2.set_ylabel("relative angle at\nrear release (deg)")
    a2.set_xlabel(f"shoe spacing $l_1 - l_2$ ({unit('length')}); dotted: nominal, dash-dot: "
                  "smallest bound")
    for ax in (a1, a2):             # beside the panel, off the curves (inside, it hid them)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)
    return fig


def verdict_rows(verdict, units: str = "US") -> list:
    """Rows (formatted strings) of the verdict table in ``units``: requirement, limit,
    nominal, margin, bound, bound margin, result."""
    from ..inputs.units import HEADLINE_QUANTITY, headline_unit, headline_value

    rows = []
    for r in verdict.rows:
        st = r.statistics
        known = r.key in HEADLINE_QUANTITY

        def shown(x, r=r, known=known):       # the key's core unit -> the study's
            return headline_value(r.key, x, units) if known and x is not None else x

        unit = headline_unit(r.key, units) if known else HEADLINE_UNITS.get(r.key, ("", ""))[1]
        sign = "≤" if r.side == "max" else "≥"
        bound = "--"
        bmargin = "--"
        if st is not None:
            if st.value is None:
                bound = f"N too small (need ≥ {st.min_samples})"
            else:
                bound = fmt(shown(st.value), ".3g")
                bmargin = fmt(shown(st.margin), "+.3g")
        rows.append([SHORT.get(r.key, r.key), f"{sign} {fmt(shown(r.limit), '.3g')} {unit}",
                     fmt(shown(r.nominal), ".3g"), fmt(shown(r.margin), "+.3g"), bound, bmargin,
                     r.outcome.upper()])
    return rows


def excursion_figure(chart, l1: float, model: str = "exact") -> Figure:
    """Design chart: the aft end's largest radial excursion against its overhang behind the
    upper c.g., one line per bore depth (session units); the rear shoe's station dotted."""
    fig = Figure(figsize=(WIDTH, 3.2), layout="constrained")
    ax = fig.subplots()
    x = cv(chart.overhang, "length")
    for d, y in zip(chart.depth, chart.excursion):
        ax.plot(x, cv(y, "length"), "o-", ms=3,
                label=f"bore {cv(d, 'length'):.3g} {unit('length')} deeper than the aft end "
                      f"at rear release ({model})")
    ax.axvline(cv(l1, "length"), color="k", ls=":", lw=0.9)
    ax.set_xlabel(f"aft end behind the upper-stage c.g. ({unit('length')}); dotted: the rear "
                  "shoe")
    ax.set_ylabel(f"largest radial excursion\nof the aft-end centre ({unit('length')})")
    legend_below(fig, [ax], ncol=1)     # below the axes: inside, it could cover a line
    return fig


def sequential_figure(verdict) -> Figure:
    """The sequential decision: for each requirement, the one-sided interval of its
    exceedance probability at each look against N, the limit 1 - p, and where it decided."""
    hist = verdict.sequential["history"]
    p = verdict.requirements.probability
    fig = Figure(figsize=(WIDTH, 3.2), layout="constrained")
    ax = fig.subplots()
    n = np.array([h["samples"] for h in hist], dtype=float)
    for j, row in enumerate(hist[-1]["rows"]):
        lo = np.array([h["rows"][j]["p_exceed_lower"] for h in hist], dtype=float)
        up = np.array([h["rows"][j]["p_exceed_upper"] for h in hist], dtype=float)
        x = n * (1.0 + 0.03 * (j - len(hist[-1]["rows"]) / 2))     # side by side
        bar = ax.errorbar(x, (lo + up) / 2, yerr=[(up - lo) / 2, (up - lo) / 2], fmt="o", ms=3,
                          capsize=2, label=f"{SHORT.get(row['key'], row['key'])}: "
                                           f"{row['outcome']}")
        bar[0].set_alpha(0.9)
    ax.axhline(1.0 - p, color="r", ls="--", lw=1.0, label=f"1 - p = {1.0 - p:.3g}")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("samples N (planned looks)")
    ax.set_ylabel(f"P(exceed), one-sided "
                  f"{100 * verdict.sequential['confidence_per_look']:.4g} % interval")
    # beside the axes, off the intervals (inside, "best" still covered some)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=6.5, frameon=False)
    return fig


def decision_findings(verdict, tails: dict) -> list:
    """Per failed or undetermined requirement: its outcome, whether more samples would
    decide it (``samples_to_decide``; None when decided or beyond reach), and its top tail
    driver (input, shift in sigma) -- numbers for the summary page."""
    out = []
    for r in verdict.rows:
        if r.outcome == "pass" or r.statistics is None:
            continue
        t = tails.get((r.key, r.side))
        top = t["drivers"][0] if t and t["drivers"] else None
        out.append({"key": r.key, "label": SHORT.get(r.key, r.key), "side": r.side,
                    "outcome": r.outcome, "samples": r.statistics.n,
                    "p_exceed_lower": r.statistics.p_exceed_lower,
                    "p_exceed_upper": r.statistics.p_exceed_upper,
                    "samples_to_decide": r.statistics.samples_to_decide,
                    "more_samples_would_decide": r.outcome == "undetermined"
                    and r.statistics.samples_to_decide is not None,
                    "top_tail_driver": None if top is None else top.input,
                    # its label (the slot table's), for text a reader sees
                    "top_tail_driver_label": None if top is None else INPUT_LABELS.get(
                        top.input, top.input.replace("_", " ")),
                    "top_tail_shift_sigma": None if top is None else top.shift_sigma})
    return out
