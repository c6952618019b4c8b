# Smoke config of `make valence3` (tests/test_make_targets.py): seconds, not a result.
seed: 30303
n_jobs: 1
backend: sequential
n_surfaces: 40
chunk: 20
levels: [0.125, 0.0625, 0.03125, 0.015625]
fit_levels: 3
min_order: 0.5
surfaces: [quadratic, cubic]
quadratic_scale: 1.0
cubic_scale: 1.0
ambiguity: {n_patches: 5, n_starts: 4, max_iter: 20}
sphere:
  n_rings: 40
  perturbations: [0.0, 0.1]
  scaled_perturbations: [1]
  N: [200]
  trials: 1
