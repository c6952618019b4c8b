# Smoke config of `make table2-large` (tests/harness/test_make_targets.py): seconds, not a result.
N:      [100, 300]
trials: [2, 1]
seed: 20260101
schemes: [G1, G2, G5, H1]
published: configs/published/table2.yaml
figure_scheme: G2
figure_max_n: 0
fit: {n_finest: 2}
g5_starts: true
n_jobs: 1
backend: sequential
scheduler: null
