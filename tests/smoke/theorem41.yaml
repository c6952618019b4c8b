# Smoke config of `make theorem41` (tests/test_make_targets.py): seconds, not a result.
seed: 41041
n_jobs: 1
backend: sequential
n_surfaces: 40
chunk: 20
levels: [0.125, 0.0625, 0.03125, 0.015625]
fit_levels: 3
min_order: 0.5
claimed_order: 2.0
order_tol: 0.2
schemes: [G1, G2, G3, G5, H1, k_min]
surface: {gradient: 0.5, quadratic: 1.0, cubic: 1.0, quartic: 1.0}
ring: {a: [0.6, 1.6], theta_deg: [50.0, 130.0]}
