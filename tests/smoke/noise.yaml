# Smoke config of `make noise` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 20260602
n_jobs: 1
backend: sequential
settings: [regular, sphere]
powers: [1, 3]
c: [0.5]
schemes: [G2, G5, H1]
regular:
  valences: [6]
  M: 40
  coefficients: {scale: 1.0}
  levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
  displace_centre: true
sphere:
  N: [200, 400]
  trials: 1
fit: {n_finest: 2, min_order: 0.3, agree_tol: 0.35}
