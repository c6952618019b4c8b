# Smoke config of `make valence3` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 30303
n_jobs: 1
backend: sequential
M: 40
chunk: 20
levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
surfaces: [quadratic, cubic]
coefficients: {scale: 1.0, cubic_scale: 1.0}
ambiguity: {M: 5, n_starts: 4, max_iter: 20}
sphere:
  M: 40
  perturbations: [0.0, 0.1]
  scaled_perturbations: [1]
  N: [200]
  trials: 1
