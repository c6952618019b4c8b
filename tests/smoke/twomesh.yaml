# Smoke config of `make twomesh` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 22022
n_jobs: 1
backend: sequential
M: 40
chunk: 20
pairs: [[3, 5], [5, 7]]
levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
surfaces: [quadratic, cubic]
schemes: [G5, H1, k_min, k_max]
coefficients: {scale: 1.0, cubic_scale: 1.0}
