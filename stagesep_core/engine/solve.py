"""The case loop: every column of a parameter array through phase 1, the hand-off,
phase 2, (optionally) the hand-off and phase 3, and the headline row.

Status codes: 0, a phase-1 code, 10 + a phase-2 code, 20 + a phase-3 code
(:data:`stagesep_core.engine.STATUS_TEXT`)."""

from __future__ import annotations

import numpy as np

from .phase import PHASE_OK, run_phase
from .plugin import N_JUMP, N_OBS1, N_OBS2, N_OBS3, N_PHASE1, N_PHASE2, N_PHASE3, headline, \
    init1, to2, to3


def solve_cases(P2d, rtol, atol, t_max, refine, out, status, n_steps):
    """All cases of a (n_params, n_cases) parameter array, one after another.

    Fills ``out`` (one headline row per case, NaN where the case failed),
    ``status`` (0, a phase-1 code, 10 + a phase-2 code or 20 + a phase-3 code) and
    ``n_steps``.  Phase 3 runs only for a model with ``N_PHASE3 > 0``.
    (One function holds the loop, not a per-case function inside a loop: each
    level of calls costs numba seconds of LLVM at the first compile.)
    """
    n_cases = P2d.shape[1]
    n_par = P2d.shape[0]
    P = np.empty(n_par + N_JUMP)      # + the jumps' sides (.jumps), 0 until phase 1 sets them
    y1 = np.empty(N_PHASE1)
    y1e = np.empty(N_PHASE1)
    pk1 = np.empty(max(N_OBS1, 1))
    y2 = np.empty(N_PHASE2)
    y2e = np.empty(N_PHASE2)
    pk2 = np.empty(max(N_OBS2, 1))
    y3 = np.empty(max(N_PHASE3, 1))
    y3e = np.empty(max(N_PHASE3, 1))
    pk3 = np.empty(max(N_OBS3, 1))
    last = 3 if N_PHASE3 > 0 else 2
    for c in range(n_cases):
        for k in range(n_par):
            P[k] = P2d[k, c]
        for k in range(N_JUMP):
            P[n_par + k] = 0.0
        row = out[c]
        init1(P, y1)
        t1 = 0.0
        t2 = 0.0
        t3 = 0.0
        steps = 0
        st = PHASE_OK
        # A loop, not separate calls: the phase number stays a run-time integer, so
        # each engine function is compiled once (not once per literal phase).
        for phase in range(1, last + 1):
            if phase == 1:
                t1, ns, st = run_phase(phase, 0.0, y1, P, rtol, atol, t_max, refine, pk1, y1e)
            elif phase == 2:
                to2(t1, y1e, P, y2)
                t2, ns, st = run_phase(phase, t1, y2, P, rtol, atol, t1 + t_max, refine, pk2, y2e)
            else:
                to3(t2, y2e, P, y3)
                t3, ns, st = run_phase(phase, t2, y3, P, rtol, atol, t2 + t_max, refine, pk3, y3e)
            steps += ns
            if st != PHASE_OK:
                st += 10 * (phase - 1)
                break
        if last == 2:
            t3 = t2
        if st == PHASE_OK:
            headline(t1, y1e, y2, t2, y2e, t3, y3e, pk1, pk2, pk3, P, row)
        else:
            for k in range(row.shape[0]):
                row[k] = np.nan
        status[c] = st
        n_steps[c] = steps
