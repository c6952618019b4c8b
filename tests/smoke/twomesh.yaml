# Smoke config of `make twomesh` (tests/test_make_targets.py): seconds, not a result.
seed: 22022
n_jobs: 1
backend: sequential
n_surfaces: 40
chunk: 20
pairs: [[3, 5], [5, 7]]
levels: [0.125, 0.0625, 0.03125, 0.015625]
fit_levels: 3
min_order: 0.5
surfaces: [quadratic, cubic]
schemes: [G5, H1, k_min, k_max]
quadratic_scale: 1.0
cubic_scale: 1.0
