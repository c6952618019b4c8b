# Smoke config of `make theorem41` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 41041
n_jobs: 1
backend: sequential
M: 40
chunk: 20
levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
claimed_order: 2.0
order_tol: 0.2
schemes: [G1, G2, G3, G5, H1, k_min]
coefficients: {gradient: 0.5, scale: 1.0, cubic_scale: 1.0, quartic_scale: 1.0}
ring: {a: [0.6, 1.6], theta_deg: [50.0, 130.0]}
