# Smoke config of `make table2` (tests/harness/test_make_targets.py): seconds, not a result.
N: [30, 100]
trials: 2
bootstrap: {resamples: 100, level: 0.95}
tail_fraction: 0.001
seed: 20260101
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1]
published: configs/published/table2.yaml
figure_scheme: null
figure_max_n: 100
fit: {n_finest: 2}
replicate_seed: 20260102
voronoi_check_max_n: 100
g5_starts: null
g5_starts_trials: 1
n_jobs: 1
backend: sequential
scheduler: null
