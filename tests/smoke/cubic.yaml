# Smoke config of `make cubic` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 53101
n_jobs: 1
backend: sequential
M: 40
chunk: 20
valences: [4, 6]
levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
linear_band: [0.75, 1.25]
schemes: [G1, G2, G5, H1, k_max]
surfaces: [quadratic, cubic]
coefficients: {scale: 1.0, cubic_scale: 1.0}
