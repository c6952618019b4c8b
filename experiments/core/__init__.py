"""The harness machinery shared by every experiment: config models, runner, outcome, sweeps, fits, reports, plots."""
