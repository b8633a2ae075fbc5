"""Figures read in print (issue 17 item 4): no two legend entries drawn alike, no legend over
a data area, no colour-bar label running into another axis' labels, bar labels from the
registries.  Fast: the figure functions on small made-up data, drawn with Agg."""

from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgba

from stagesep_core import plots
from stagesep_core.figures import plots_margins as pm
from stagesep_core.studies.contributions import InputContribution, RegressionContributions
from stagesep_core.studies.dispersions import SLOT_TABLE

RATE = "upper_lateral_rate_at_rear_release_deg_s"
CONE = "coning_angle_at_rear_release_deg"


def _drawn(fig):
    FigureCanvasAgg(fig).draw()
    return fig.canvas.get_renderer()


def _legends(fig):
    return list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend()]


def _look(handle):
    """What tells a legend entry apart: colour, line style, marker."""
    return (to_rgba(handle.get_color()), handle.get_linestyle(), handle.get_marker())


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_reference_panels_case_curves_never_look_like_a_model_curve():
    """Notebook 04's fit figure: the misfit of each model (1-D, the model's style) and the
    three cases of each model (2-D) in one legend; before, "longren" and "longren, case 3"
    were the same red dash-dot."""
    x = np.linspace(1.0, 8.0, 15)
    models = ["longren", "corrected"]
    panels = [dict(series={m: x ** 2 for m in models}, ylabel="misfit", logy=True,
                   styles={m: plots.MODEL_STYLE[m] for m in models})]
    panels.append(dict(series={m: np.outer(x, [1.0, 2.0, 3.0]) for m in models}, ylabel="rate",
                       band=(30.0, 5.0, "paper"),
                       styles={m: dict(color=plots.MODEL_STYLE[m]["color"]) for m in models}))
    fig = plots.reference_panels(x, panels, xlabel="travel")
    (legend,) = _legends(fig)
    lines = [(t.get_text(), _look(h)) for t, h in zip(legend.get_texts(), legend.legend_handles)
             if hasattr(h, "get_linestyle") and hasattr(h, "get_marker")]
    assert len(lines) == 2 + 6, [t for t, _ in lines]
    looks = [look for _, look in lines]
    assert len(set(looks)) == len(looks), lines


def _no_legend_over_data(fig):
    renderer = _drawn(fig)
    data = [ax.get_window_extent(renderer) for ax in fig.axes]
    for leg in _legends(fig):
        box = leg.get_window_extent(renderer)
        hit = [i for i, d in enumerate(data) if _overlap(box, d)]
        assert not hit, f"legend {[t.get_text() for t in leg.get_texts()]} over axes {hit}"


def test_monte_carlo_distributions_legend_is_off_the_data():
    rng = np.random.default_rng(0)
    cols = {RATE: rng.gamma(4.0, 2.0, 500), CONE: rng.gamma(4.0, 1.5, 500)}
    mc = SimpleNamespace(status=np.zeros(500, int), column=lambda k: cols[k])
    fig = pm.distributions(mc, [RATE, CONE], nominal={RATE: 7.0, CONE: 5.0},
                           limits={RATE: 15.0, CONE: 10.0}, bounds={RATE: 18.0, CONE: 12.0},
                           probability=0.99)
    _no_legend_over_data(fig)
    assert len(_legends(fig)) == 1


def test_robust_tuning_legends_are_off_the_data():
    s = np.linspace(1.0, 6.0, 11)
    t = SimpleNamespace(probability=0.99865, confidence=0.9, spacing=s, best_spacing=4.0,
                        rate_bound=10 - s, rate_median=8 - s, angle_bound=s / 3,
                        angle_median=s / 4)
    _no_legend_over_data(pm.robust_tuning_chart(t, 2.5))


def test_sequential_and_clearance_figures_keep_legends_off_the_data():
    rows = lambda k: [dict(key=key, outcome="fail", p_exceed_lower=0.01 / k, p_exceed_upper=0.03 / k)
                      for key in (RATE, CONE, "relative_angle_at_rear_release_deg")]
    verdict = SimpleNamespace(
        requirements=SimpleNamespace(probability=0.99865),
        sequential={"history": [dict(samples=4000 * k, rows=rows(k)) for k in (1, 2, 3)],
                    "confidence_per_look": 0.9833})
    _no_legend_over_data(pm.sequential_figure(verdict))
    x = np.linspace(0.0, 1.3, 13)
    chart = SimpleNamespace(overhang=x, depth=np.array([0.0, 0.2, 0.4]),
                            excursion=np.array([0.01 + 0.02 * x ** 2 * (1 + k) for k in range(3)]))
    _no_legend_over_data(pm.excursion_figure(chart, 0.42))


def _fake_results(n=3):
    t = np.linspace(0.0, 0.4, 81)
    out = []
    for k in range(n):
        w = np.sin(8 * t + k)
        out.append(SimpleNamespace(
            t=t, phase=np.where(t < 0.27, 1, 2), model="exact",
            vehicle=SimpleNamespace(name=f"case {k + 1}"),
            upper_lateral_rate=0.1 + 0.01 * w, lower_lateral_rate=0.05 + 0.01 * w,
            relative_angle=0.01 * t, coning_angle=0.1 + 0.01 * w, f1=100 + w, g1=50 + w,
            tipoff_moment=300 + 10 * w))
    return out


def test_fig2_columns_names_each_case_once_and_keeps_the_scales():
    res = _fake_results()
    for r in res:
        r.friction, r.t_front_release, r.t_rear_release = 30 + r.f1 * 0, 0.27, 0.4
    fig = plots.fig2_columns({"longren": res, "exact": res}, tmax=0.4,
                             ylims=[(0, 10), (0, 1), (0, 40)])
    _no_legend_over_data(fig)
    (legend,) = _legends(fig)
    assert [t.get_text() for t in legend.get_texts()] == ["case 1", "case 2", "case 3"]
    looks = [_look(h) for h in legend.legend_handles]
    assert len(set(looks)) == 3
    grid = np.array(fig.axes[:6]).reshape(3, 2)
    for row in grid:
        assert row[0].get_ylim() == row[1].get_ylim()
    assert [a.get_title() for a in grid[0]] == ["model longren", "model exact"]


def test_combined_history_figures_keep_their_legend_below():
    _no_legend_over_data(plots.phase2_histories(_fake_results()))
    x = np.linspace(0.0, 20000.0, 7)
    ys = {"longren": (x, np.sqrt(x)), "exact": (x[::3], 0 * x[::3] + 8.0)}
    fig = plots.lines_panels([(ys, "rate"), (ys, "angle")], xlabel="u1",
                             vlines={"nominal": 7433.0})
    _no_legend_over_data(fig)
    assert len(fig.axes) == 2


def _text_boxes(fig):
    """(axes, text, drawn box) of every axis label and tick label (colour bars included)."""
    renderer = _drawn(fig)
    out = []
    for ax in fig.axes:
        for t in (ax.xaxis.label, ax.yaxis.label, *ax.get_xticklabels(), *ax.get_yticklabels()):
            if t.get_text() and t.get_visible():
                out.append((ax, t.get_text(), t.get_window_extent(renderer)))
    return out


def _gap(a, b) -> float:
    dx, dy = max(b.x0 - a.x1, a.x0 - b.x1, 0.0), max(b.y0 - a.y1, a.y0 - b.y1, 0.0)
    return float(np.hypot(dx, dy))


#: Least clear space between a colour bar's label and another axes' text (inches).
MIN_GAP_IN = 0.2


@pytest.mark.parametrize("which", ["heatmap_pair", "scatter_circle"])
def test_colour_bar_labels_keep_clear_of_other_axes_labels(which):
    """Before, the circle figure's colour-bar label sat 0.085 in from the right panel's
    axis label (they read as one in print)."""
    if which == "heatmap_pair":
        x, y = np.linspace(1, 6, 12), np.linspace(20, 38, 10)
        z = np.add.outer(y, x)
        fig = plots.heatmap_pair(x, y, z, z * 0.5, xlabel="shoe spacing (ft)",
                                 ylabel="spin rate (rad/s)",
                                 zlabels=("lateral rate at rear release (deg/s)",
                                          "coning angle, Eq. (60) (deg)"),
                                 contour_z=z, contour_levels=[30, 40], contour_label="roll",
                                 points={"Scanner": (2.5, 29.8)})
    else:
        ph = np.arange(36) * 10.0
        fig = plots.scatter_circle(np.cos(np.radians(ph)) * 0.05, np.sin(np.radians(ph)) * 0.05,
                                   {"nominal spacing": 8 + np.sin(np.radians(ph)),
                                    "best spacing": 2 + np.sin(np.radians(ph))},
                                   phase_deg=ph, value_label="lateral rate at rear release (deg/s)",
                                   marks={"case 1": 0.0, "case 3": 180.0})
    boxes = _text_boxes(fig)
    bars = [a for a in fig.axes if a.get_label() == "<colorbar>"]
    assert bars
    close = []
    for cax in bars:
        for lab in (cax.xaxis.label, cax.yaxis.label):
            if not lab.get_text():
                continue
            box = lab.get_window_extent(fig.canvas.get_renderer())
            close += [(lab.get_text(), text, round(_gap(box, b) / fig.dpi, 3))
                      for ax, text, b in boxes if ax is not cax and _gap(box, b) < MIN_GAP_IN * fig.dpi]
    assert not close, close


def test_contributions_bar_labels_come_from_the_slot_table():
    """Every regressor of the dispersion-slot table is labelled by its registry label in the
    contributions chart: no raw column key (e.g. ``upper_ixy_slug_ft2``) as a bar label."""
    rows = [InputContribution(r.column, 1.0, 0.1 * (k + 1), 1.0 / 64)
            for k, r in enumerate(SLOT_TABLE) if r.regressor]
    assert len(rows) > 20
    reg = {key: RegressionContributions(key, 100, 0, 0.8, rows) for key in (RATE, CONE)}
    for units in ("US", "SI"):
        fig = pm.contributions_chart(reg, [RATE, CONE], top=len(rows), units=units)
        _drawn(fig)
        shown = [t.get_text() for ax in fig.axes for t in ax.get_yticklabels()]
        assert len(shown) == 2 * len(rows)
        raw = [s for s in shown if re.search(r"\b[a-z0-9]+(?:_[a-z0-9]+){2,}\b", s)]
        assert not raw, raw
        labels = {r.label for r in SLOT_TABLE}
        assert set(shown) <= labels, set(shown) - labels
