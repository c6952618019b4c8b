# Smoke config of `make surfaces` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 20260601
n_jobs: 1
backend: sequential
surfaces: [ellipsoid, torus]
N: [200, 400]
trials: 1
schemes: [G2, G4_mixed, G5, H1]
area_uniform: true
ellipsoid: {axes: [1.0, 1.5, 2.0]}
torus: {R: 1.0, r: 0.4}
fit: {n_finest: 2, min_order: 0.3}
