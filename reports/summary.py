"""The report's summary page and conclusions, written from the notebooks' findings.

Every number here comes from the typed findings records of the executed notebooks
(:mod:`stagesep_core.studies.workbook.findings`, read by attribute: a finding missing or
misspelled fails the build naming it); this module only chooses words and formats.  References ``{fig:NAME}``, ``{tab:NAME}``, ``{sec:NN}`` are resolved
by the build like those of the notebooks.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:   # annotations only: build_report.py --print-slug imports this module
    from stagesep_core.studies.workbook.findings import Findings, Margins, Physics   # before the venv

RATE = "upper_lateral_rate_at_rear_release_deg_s"
PEAK = "upper_lateral_rate_peak_deg_s"
ANGLE = "relative_angle_at_rear_release_deg"
CONE = "coning_angle_at_rear_release_deg"
DXLOSS = "separation_velocity_decrease_pct"
ROLL = "roll_between_releases_deg"
#: Headline keys on which "corrected agrees with exact" is measured.
AGREEMENT_KEYS = (PEAK, RATE, ANGLE, CONE, DXLOSS, ROLL)

MODELS_TEXT = (
    "`longren`, the paper's reduced equations as printed (Eqs. 1-62; symbols garbled in the "
    "scanned copy restored); `exact`, two rigid bodies from first principles, rails enforced "
    "exactly, Coulomb friction at each shoe (the default everywhere); `corrected`, the reduced "
    "equations repaired where `exact` shows them wrong.")
#: The same, for a study the reduced models cannot take (a separation system).
EXACT_ONLY_TEXT = (
    "`exact`, two rigid bodies from first principles, rails enforced exactly, Coulomb friction "
    "at each shoe, with {name}'s springs and thrust; the paper's reduced equations (`longren`, "
    "and `corrected`, their repaired form) have no forces between the stages but the shoes', "
    "so they are left out of this study.")


def _span(values) -> tuple[float, float]:
    return min(values), max(values)


def _u1_facts(phys: Physics) -> dict:
    """Rates of each model at u1 = 0 and at the vehicle's u1, and the spread over u1."""
    out = {}
    for m, d in phys.u1.items():
        u1, rate = d.u1, d.rate
        at0 = rate[u1.index(0.0)] if 0.0 in u1 else None
        nom = min(range(len(u1)), key=lambda i: abs(u1[i] - phys.u1_nominal))
        out[m] = dict(at0=at0, nominal=rate[nom], spread=max(rate) - min(rate))
    return out


def facts(f: Findings) -> dict:
    """The numbers the summary and the conclusions quote, from the findings."""
    p1, p2, sens, phys = f.phase1, f.phase2, f.sensitivity, f.physics
    first = phys.first
    hl = phys.headline
    out = {"first": first, "hl": hl, "u1": _u1_facts(phys), "sens": sens, "phys": phys}
    if "exact" in hl and "corrected" in hl:
        out["agree_pct"] = 100 * max(abs(hl["corrected"][k] - hl["exact"][k]) / abs(hl["exact"][k])
                                     for k in AGREEMENT_KEYS if hl["exact"][k])
    exact_cases = p2.headline.get("exact", {})
    out["rates"] = [s[RATE] for s in exact_cases.values()]
    out["cones"] = [s[CONE] for s in exact_cases.values()]
    row = p1.row(p1.first, "exact")
    out["p1_loss"] = row.dx_loss_pct if row else None
    return out


def _finding_models(x: dict, refs: bool) -> list[str]:
    hl, u = x["hl"], x["u1"]
    out = []
    if "longren" in hl and "exact" in hl:
        lp, ep = hl["longren"][PEAK], hl["exact"][PEAK]
        la, ea = hl["longren"][ANGLE], hl["exact"][ANGLE]
        ref = " (Tables {tab:headline} and {tab:u1}, Figure {fig:u1})" if refs else ""
        text = (f"**The printed equations are not physics.** At the vehicle's forward speed they "
                f"give a phase-2 peak lateral rate of {lp:.2f} deg/s against {ep:.2f} deg/s in the "
                f"exact model ({lp / ep:.1f} times as much) and a relative angle at the rear-shoe "
                f"release of {la:.3f} deg against {ea:.3f} deg.")
        if "longren" in u and u["longren"]["at0"] is not None:
            others = [u[m]["spread"] for m in ("exact", "corrected") if m in u]
            text += (f" The cause is the forward-speed terms $u_1(q_2-q_1)$, $u_1(r_1-r_2)$ of "
                     f"Eqs. (39)-(40): the printed equations' rate at the rear-shoe release moves "
                     f"from {u['longren']['at0']:.2f} deg/s at $u_1 = 0$ to "
                     f"{u['longren']['nominal']:.2f} deg/s at the vehicle's $u_1$")
            text += (f", while exact and corrected change by less than {max(others):.1e} deg/s "
                     "over the same speeds" if others else "")
            text += f"{ref}."
        out.append(text)
    if "agree_pct" in x:
        ref = " (Table {tab:u1})" if refs else ""
        out.append(f"{claim_corrected(x['agree_pct'])}{ref}.")
    return out


def _finding_vehicle(x: dict, name: str, refs: bool) -> list[str]:
    out = []
    if x["rates"]:
        lo, hi = _span(x["rates"])
        clo, chi = _span(x["cones"])
        rate = f"{lo:.2f}" if len(x["rates"]) == 1 else f"{lo:.2f}-{hi:.2f}"
        cone = f"{clo:.2f}" if len(x["cones"]) == 1 else f"{clo:.2f}-{chi:.2f}"
        ref = " (Table {tab:headline}, Figure {fig:p2})" if refs else ""
        loss = x["hl"].get("exact", {}).get(DXLOSS)
        out.append(f"**What is left at the rear-shoe release** (exact model): {name}'s upper stage "
                   f"turns at {rate} deg/s and cones by {cone} deg (Eq. 60){ref}; friction takes "
                   + (f"{loss:.2f} % of the separation velocity" if loss is not None else
                      "part of the separation velocity")
                   + (f", {x['p1_loss']:.2f} % of it while all shoes are on." if x["p1_loss"] is not None
                      else "."))
    s = x["sens"]
    nom, best, worst = s.nominal, s.best, s.worst
    L = s.length_unit
    edge = (" This spacing lies at the edge of the scanned range: a boundary result, not an "
            "optimum." if best.boundary else "")
    ref = " (Figures {fig:map}, {fig:tuning} and {fig:spin-scan}, Table {tab:tuning})" if refs else ""
    out.append(f"**The shoe spacing sets the outcome through the roll angle between the releases.** "
               f"At the nominal spacing ({nom.spacing:.3f} {L}) the vehicle rolls "
               f"{nom.roll:.0f} deg and keeps {nom.rate:.2f} deg/s (model {s.model}); the "
               f"best scanned spacing, {best.spacing:.3f} {L} ({best.roll:.0f} deg of roll), "
               f"leaves {best.rate:.2f} deg/s at the nominal spin, but {worst[1].rate:.2f} "
               f"deg/s at {worst[1].spin:.1f} rad/s, the worst spin of "
               f"{s.spin_range[0]:.1f}-{s.spin_range[1]:.1f} rad/s (nominal spacing: "
               f"{worst[0].rate:.2f} deg/s at {worst[0].spin:.1f} rad/s){ref}.{edge}")
    r = s.rail
    ref = " (Figure {fig:rail}, Table {tab:rail})" if refs else ""
    if refs:
        out.append(f"**The rail length matters**: over phase-1 travels of {r.travel[0]:.2f}-"
               f"{r.travel[1]:.2f} {L} the rate at the rear-shoe release ranges from "
               f"{r.rate_min:.2f} to {r.rate_max:.2f} deg/s{ref}.")
    return out


def _finding_paper(x: dict, refs: bool) -> list[str]:
    phys = x["phys"]
    if not phys.paper:
        return []
    n = len(next(iter(phys.paper.values())))
    hits = {m: sum(r.within for r in rows) for m, rows in phys.paper.items()}
    ref = " (Table {tab:paper})" if refs else ""
    text = ("**The paper's own numbers** come from its printed equations: of its "
            f"{n} stated results, " + ", ".join(f"`{m}` reproduces {k}" for m, k in hits.items())
            + ref + ".")
    fits = phys.fit
    if fits:
        ref = " (Figure {fig:fit}, Table {tab:fit})" if refs else ""
        parts = [f"`{m}` at the edge of the scan (no travel reproduces the paper)" if d.boundary
                 else f"`{m}` best at {d.travel:.2f} ft" for m, d in fits.items()]
        text += (" Fitted over the unknown rail length: " + "; ".join(parts)
                 + f"{ref}; the core's default travel is {phys.default_travel_ft:.2f} ft.")
    return [text]


def _finding_conservation(x: dict, refs: bool) -> list[str]:
    d = x["phys"].drift
    ref = " (Figure {fig:conservation}, Table {tab:conservation})" if refs else ""
    return [f"**The exact model conserves** energy plus friction work to a relative "
            f"{d.energy:.1e} and the angular-momentum vector to {d.momentum:.1e}{ref}."]


def findings_list(x: dict, name: str, refs: bool) -> list[str]:
    """The findings; the summary page (``refs`` False) keeps the main ones (the
    printed equations' error and what is left at the rear-shoe release); the
    conclusions have all of them."""
    models = _finding_models(x, refs)
    if not refs:     # the spacing finding is in the advice on the summary page
        return models[:1] + _finding_vehicle(x, name, refs)[:1]
    return (models + _finding_vehicle(x, name, refs) + _finding_paper(x, refs)
            + _finding_conservation(x, refs))


#: "corrected reproduces exact" is said only where they agree to this (%, every agreement key).
AGREE_PCT = 1.0
#: "About a whole turn between the releases is best" only where the best spacing rolls
#: 360 deg within this (deg).
WHOLE_TURN_DEG = 60.0


def claim_design_model(reduced_ran: bool) -> str:
    """The model to design with; the printed equations are warned against only where the
    study ran them (a separation system leaves them out)."""
    if reduced_ran:
        return ("Design with `exact` (the default), never with the printed Eqs. (39)-(51) or a "
                "reduced model that keeps the forward speed.")
    return "Design with `exact`, the one model of this study."


def claim_corrected(agree_pct: float) -> str:
    """``corrected`` against ``exact``: it reproduces it only within :data:`AGREE_PCT`."""
    if agree_pct <= AGREE_PCT:
        return (f"**`corrected` reproduces `exact`**: its rates, angles and velocity decrease "
                f"differ from the exact model's by at most {agree_pct:.2g} %")
    return (f"**`corrected` departs from `exact`** for this vehicle: its rates, angles and "
            f"velocity decrease differ from the exact model's by up to {agree_pct:.2g} %")


def claim_best_spacing(best, length_unit: str) -> str:
    """What is best at the nominal spin: "about a whole turn" only where it is one."""
    if abs(best.roll - 360.0) <= WHOLE_TURN_DEG:
        return (f"at the nominal spin alone about a whole turn between the releases is best "
                f"(here {best.spacing:.3f} {length_unit}, Section {{sec:03}})")
    return (f"at the nominal spin alone the best scanned spacing, {best.spacing:.3f} "
            f"{length_unit}, rolls the vehicle {best.roll:.0f} deg between the releases "
            "(Section {sec:03})")


def claim_rail_length(paper: bool, spread: str = "") -> str:
    """The rail length: to be fixed where the data do not give it (the paper's Scanner)."""
    return f"Fix the rail length in the design data{spread}." if paper else ""


def advice(x: dict, f: Findings | None = None, short: bool = False) -> list[str]:
    """What a designer should do, from the numbers (``f``: all findings, for the
    robust tuning of notebook 05 when it ran)."""
    s = x["sens"]
    out = [claim_design_model("longren" in x["hl"])]
    best, worst = s.best, s.worst
    rob = f.robust if f is not None else None
    tail = ("; a spacing tuned for one spin can be worse than the nominal one at another"
            if worst[1].rate > worst[0].rate else "")
    text = (f"Choose the shoe spacing for the spin range: "
            f"{claim_best_spacing(best, s.length_unit)}{tail}")
    if rob:
        text += (f". Under {rob.scatter} (the tuning Monte Carlo of "
                 "Section {sec:05}, not the verdict's) "
                 + (f"the bound on the rate at rear release is lowest at the scan's edge, "
                    f"{rob.best_spacing:.3g} {rob.length_unit} "
                    f"({rob.rate_bound_best:.2f} against {rob.rate_bound_nominal:.2f} "
                    "deg/s at the nominal spacing): widen the scan (notebook 05's "
                    "`tuning_range`) before choosing" if rob.boundary else
                    f"{rob.best_spacing:.3g} {rob.length_unit} is the spacing to choose "
                    f"(bound on the rate at rear release {rob.rate_bound_best:.2f} against "
                    f"{rob.rate_bound_nominal:.2f} deg/s at the nominal spacing; relative-angle "
                    f"bound {rob.angle_bound_best:.2f} deg, from "
                    f"{rob.angle_bound_nominal:.2f})"))
    out.append(text + "." + (" Widen the scan of Section {sec:03} too: its best spacing is on "
                             "its edge (`spacing_range` of notebook 03)." if best.boundary
                             else ""))
    circle = s.circle
    spread = (f" (over the Eq. (63) circle the rate at rear release spans "
              f"{circle.rate_min[0]:.2f}-{circle.rate_max[0]:.2f} deg/s)" if circle else "")
    rail = claim_rail_length(x["phys"].paper is not None, "" if short else spread)
    if not rail:
        return out
    if short:                     # page 1: one line less, the first bullet has room for it
        out[0] += " " + rail
    else:
        out.append(rail)
    return out


def _why_not_passed(m: Margins) -> str:
    """What decides each failed or undetermined requirement (the numbers of the table
    above, from the verdict's Monte Carlo) and what would change it: one line per kind."""
    tail, nominal, few = [], [], []
    for name, limit, nom, nmargin, bound, _, result in m.rows:
        if result == "PASS":
            continue
        if bound.startswith("N too small"):
            few.append(f"*{name}* ({bound.removeprefix('N too small ')})")
        elif str(nmargin).startswith("-"):
            nominal.append(f"*{name}* ({nom} against {limit})")
        else:
            tail.append(f"*{name}*")
    lines = []
    if tail:
        lines.append("Nominal inside the limit, bound outside it: "
                     + "; ".join(tail) + ". The scatter "
                     "decides: Section {sec:05} ranks the dispersions that drive it; narrowing "
                     "them, or a nominal farther from the limit, would pass.")
    if nominal:
        lines.append("The nominal separation already misses: " + "; ".join(nominal)
                     + ". The design must change (the shoe spacing, Section {sec:03}).")
    if few:
        lines.append(f"Too few samples ({m.samples}) to show the bound: " + "; ".join(few)
                     + ". More `samples` in notebook 05 decide it.")
    return " ".join(lines) + ("\n" if lines else "")


def verdict_markdown(m: Margins | None) -> str:
    """The verdict table of notebook 05 (nominal and bound, margin, pass/fail), or "" when
    the study has no verdict (``m`` None)."""
    if m is None:
        return ""
    head = "| requirement | limit | nominal | margin | bound | bound margin | result |"
    rule = "|:---------------------------------|----------:|-------:|-------:|-------:|-------:|:-----|"
    rows = ["| " + " | ".join(str(c).replace("|", "\\|") for c in r) + " |" for r in m.rows]
    tail = ""
    if m.pointing_nominal is not None:
        pb = m.pointing_bound
        inh, sep = m.pointing_inherited, m.pointing_from_separation
        # the split, each part by its name (a release at t = 0 with no rails)
        tail += (f" Total pointing error at upper-stage ignition (the upper stage's angular "
                 f"momentum against the vehicle's at staging): {m.pointing_nominal:.1f} deg"
                 + (f" (bound {pb:.1f} deg)" if pb is not None else "")
                 + ("." if inh is None or sep is None else
                    f"; *pointing inherited* (a release at staging with no guidance) "
                    f"{inh:.1f} deg, *pointing from the separation* {sep:.1f} deg."))
    items = []
    groups = {}                          # requirements decided alike and driven alike: one line
    for d in m.decisions:                # failed/undetermined: what drives it, would N decide
        driver = d.top_tail_driver_label or d.top_tail_driver
        key = (d.outcome, d.more_samples_would_decide, d.samples_to_decide, driver)
        groups.setdefault(key, []).append(d)
    for (outcome, more, n_decide, driver), ds in groups.items():
        how = (f"about {n_decide} samples would likely decide {'it' if len(ds) == 1 else 'them'}"
               if more else f"decided at N = {ds[0].samples}" if outcome == "fail"
               else "more samples within reach would not decide it")
        shifts = [d.top_tail_shift_sigma for d in ds if d.top_tail_shift_sigma is not None]
        span = (f"{min(shifts):+.1f} to {max(shifts):+.1f}" if len(shifts) > 1
                else f"{shifts[0]:+.2f}" if shifts else "")
        items.append(f"- {outcome} ({how}): {', '.join(d.label for d in ds)}"
                     + (f"; top tail driver {driver} ({span} sigma in the worst samples): "
                        "narrow its scatter or move the nominal away from the limit "
                        "(Section {sec:05})" if driver is not None else "") + ".")
    return (f"**Verdict: {m.verdict.upper()}** (the Monte Carlo of Section {{sec:05}}: "
            f"{m.model} model, {m.samples} samples, {m.failed} failed, drawn "
            f"sequentially until decided; limits of `{m.requirements}`"
            + (", illustrative" if m.illustrative else "")
            + f"). A requirement passes only if its **bound** ({100 * m.probability:g} % of "
            f"separations within it, at {100 * m.confidence:g} % confidence) is inside the "
            f"limit; the nominal margin alone does not decide.{tail}\n\n"
            + "\n".join([head, rule, *rows]) + "\n\n"
            + ("\n".join(items) + "\n" if items else _why_not_passed(m)))


def _case_statement(f: Findings, x: dict) -> str:
    """Which initial-rate cases the findings' numbers are of, said once."""
    cases = list(f.phase2.headline.get("exact", {}))
    if len(cases) <= 1 or cases == [x["first"]]:
        return x["first"] if x["first"].startswith("case") else "the vehicle's initial rates"
    if all(c.startswith("case ") for c in cases):
        return (f"one number: {x['first']}; a range: over cases "
                f"{cases[0].removeprefix('case ')}-{cases[-1].removeprefix('case ')}")
    return f"one number: {x['first']}"


def summary_markdown(f: Findings, name: str, travel_text: str, requirements_how: str = "") -> str:
    """The one-page summary at the start of the report; ``requirements_how`` (a command)
    is how to give requirements when the study has none."""
    x = facts(f)
    items = "\n".join(f"{i}. {t}" for i, t in enumerate(findings_list(x, name, refs=False), 1))
    todo = "\n".join(f"- {t}" for t in advice(x, f, short=True))
    verdict = verdict_markdown(f.margins) or (
        f"**Verdict: none**: no requirements file for {name}, so nothing is judged; give "
        f"one with {requirements_how or '`make report REQUIREMENTS=FILE.toml`'} "
        "(format: `docs/verdicts.md`).\n")
    reduced = "longren" in f.phase2.headline      # the models the notebooks ran
    models = (f"**Three models** of the same event: {MODELS_TEXT}" if reduced
              else f"**The model**: {EXACT_ONLY_TEXT.format(name=name)}")
    return (f"**The question.** When the rear guide shoes of {name} come free, how fast is the "
            "upper stage turning and how far is it coned; "
            + ("can Longren's printed equations predict it; " if reduced else "")
            + "does the separation meet its requirements?\n\n"
            f"{models}\n\n"
            f"**Findings** ({_case_statement(f, x)}, {travel_text}; all of them"
            + (", with the paper's own numbers," if x["phys"].paper else "")
            + f" in the Conclusions):\n\n{items}\n\n"
            + (f"{verdict}\n" if verdict else "")
            + f"**What a designer should do.**\n\n{todo}\n")


def conclusions_markdown(f: Findings, name: str) -> str:
    """The conclusions section at the end (with figure and table references)."""
    x = facts(f)
    items = "\n".join(f"{i}. {t}" for i, t in enumerate(findings_list(x, name, refs=True), 1))
    todo = "\n".join(f"- {t}" for t in advice(x, f))
    return (f"The study of {name} supports these conclusions (every number is computed by the "
            "notebooks of this report):\n\n" + items
            + "\n\nFor a designer:\n\n" + todo + "\n")
