"""Runs: one case (solve_ivp phases, SeparationResult) and many cases (executors, chunks, tables)."""
