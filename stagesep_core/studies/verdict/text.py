"""The text table of a separation verdict (``stagesep check``)."""

from __future__ import annotations

import math

__all__ = ["format_verdict"]


def _num(x) -> str:
    if x is None:
        return ""
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    return f"{x:.4g}"


def _margin_text(m, rel) -> str:
    if m is None:
        return ""
    text = _num(m)
    if rel is not None and math.isfinite(rel):
        text += f" ({100.0 * rel:.0f}%)"
    return text


def _cells(r, with_stats: bool, system: str, label_unit) -> list:
    label, unit = label_unit(r.key, system)
    op = "<=" if r.side == "max" else ">="
    cells = [label, unit, f"{op} {r.limit:g}", _num(r.nominal) if math.isfinite(r.nominal) else
             "failed", _margin_text(r.margin, r.relative_margin)]
    st = r.statistics
    if with_stats:
        if st is None or st.rank is None:
            cells += [f"N too small: need >= {st.min_samples}" if st else "", "", "", ""]
        else:
            lo, hi = st.scatter
            cells += [_num(st.value), f"[{_num(lo) or '?'}, {_num(hi) or '?'}]",
                      f"{st.rank}/{st.n}", _margin_text(st.margin, st.relative_margin)]
        cells += [f"{st.exceed}/{st.n} = {st.p_exceed:.3g}",
                  f"[{st.p_exceed_lower:.2g}, {st.p_exceed_upper:.2g}]",
                  "" if st.samples_to_decide is None else f"~{st.samples_to_decide}"]
    cells.append({"pass": "pass", "fail": "FAIL", "undetermined": "undetermined"}[r.outcome])
    return cells


def _row_notes(rows, label_unit) -> list:
    """Row notes, each text once, prefixed by the rows it concerns unless all."""
    groups = {}
    for r in rows:
        for n in (r.note, r.statistics.note if r.statistics else ""):
            if n:
                label = label_unit(r.key, "US")[0]
                groups.setdefault(n, [])
                if label not in groups[n]:
                    groups[n].append(label)
    every = {label_unit(r.key, "US")[0] for r in rows}
    return [n if set(labels) == every else f"{'; '.join(labels)}: {n}"
            for n, labels in groups.items()]


def format_verdict(v, label_unit) -> str:
    """Aligned text of a :class:`~stagesep_core.studies.verdict.Verdict`: one line per requirement,
    the sequential looks, the joint statement, the overall verdict (``label_unit(key,
    system) -> (label, unit)``)."""
    req = v.requirements
    with_stats = any(r.statistics is not None for r in v.rows)
    head = ["requirement", "unit", "limit", "nominal", "margin"]
    if with_stats:
        c = next(r.statistics.confidence for r in v.rows if r.statistics is not None)
        head += ["bound", "bound 90 % range", "rank", "margin", "P(exceed)",
                 f"one-sided {100 * c:.4g} %", "N to decide"]
    head.append("verdict")
    table = [head] + [_cells(r, with_stats, v.units, label_unit) for r in v.rows]
    widths = [max(len(row[j]) for row in table) for j in range(len(head))]
    left = {0, 1, len(head) - 1}
    lines = [f"Separation verdict: {v.vehicle}, model {v.model}, requirements {req.source}"]
    if with_stats:
        seed = "" if v.seed is None else f", seed {v.seed}"
        lines.append(f"Bound: {100 * req.probability:g} % coverage at {100 * req.confidence:g} % "
                     f"confidence (order statistics); {v.n_samples} samples{seed}, "
                     f"{v.n_failed} failed")
    for row in table:
        lines.append("  ".join(c.ljust(w) if j in left else c.rjust(w)
                               for j, (c, w) in enumerate(zip(row, widths))).rstrip())
    lines += [f"note: {n}" for n in v.notes]
    lines += [f"note: {n}" for n in _row_notes(v.rows, label_unit)]
    if v.sequential:
        sq = v.sequential
        lines.append(f"sequential: looks at N = {', '.join(map(str, sq['looks']))}; each at "
                     f"{100 * sq['confidence_per_look']:.4g} % (Bonferroni over the looks: "
                     f"error rates <= {100 * (1 - req.confidence):g} %); stopped at "
                     f"N = {sq['stopped_at']} ({sq['reason']})")
    if v.joint:
        j = v.joint
        lines.append(f"joint: {j['exceedances']}/{j['samples']} samples beyond at least one "
                     f"limit, P(any) in [{j['p_exceed_lower']:.2g}, {j['p_exceed_upper']:.2g}] "
                     f"(one-sided {100 * j['confidence']:.4g} %): {j['outcome']}; all "
                     f"{j['requirements']} passing would hold together with confidence >= "
                     f"{100 * j['bonferroni_confidence']:.3g} % (Bonferroni)")
    counts = {o: sum(r.outcome == o for r in v.rows) for o in ("fail", "undetermined")}
    why = ", ".join(f"{n} {'failed' if o == 'fail' else o}" for o, n in counts.items() if n)
    if v.outcome == "pass":
        lines.append(f"verdict: PASS (all {len(v.rows)} requirements met)")
    elif v.outcome == "fail":
        lines.append(f"verdict: FAIL ({why} of {len(v.rows)} requirements)")
    else:
        lines.append(f"verdict: NOT DEMONSTRATED ({why} of {len(v.rows)} requirements)")
    return "\n".join(lines)
