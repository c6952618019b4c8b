# Smoke config of `make meshers` (tests/harness/test_make_targets.py): seconds, not a result.
seed: 20261219
n_jobs: 1
backend: sequential
surfaces: [ellipsoid]
families: [random, marching_cubes, gmsh, loop, remeshed, cad]
h: {coarsest: 0.4, n_levels: 2, ratio: 0.7071}
loop_levels: [0, 1]
trials: 1
schemes: [G1, G2, G5, H1]
fit: {n_finest: 2, min_order: 0.5}
