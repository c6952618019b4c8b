# Smoke config of `make table1` (tests/harness/test_make_targets.py): seconds, not a result.
valences: [4, 6]
schemes: [G1, G2, G4_mixed, G5, H1]
M: 20
chunk: 10
coefficients: {family: uniform, scale: 10.0, cubic_scale: 10.0}
surface: quadratic
levels: {coarsest: 0.125, n_levels: 4, ratio: 0.5}
fit: {n_finest: 3, min_order: 0.5}
symmetry_check: {enabled: true, M: 10, cubic_scale: 10.0}
level_scan: {enabled: true, M: 10}
published: configs/published/table1.yaml
calibration_cells: ["4:G2", "4:G5"]
seed: 7
n_jobs: 2
backend: loky        # the process pool of configs/table1.yaml (the other smoke configs run sequential, for time)
