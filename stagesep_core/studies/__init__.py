"""Studies: sweeps, Monte Carlo, requirements, order statistics, verdicts, contributions, design, the paper."""
