# Smoke config of `make counterexample` (tests/harness/test_make_targets.py): seconds, not a result.
c_values: [-1.0, 0.0, 1.0]
r: 1.0e-3
levels: {coarsest: 0.25, n_levels: 4, ratio: 0.5}
schemes: [G1, G2, G4_mixed, G5]
