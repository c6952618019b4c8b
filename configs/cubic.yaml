# Regular vertices (Section 7, eq:lk) on quadratic vs cubic patches, valences 3..10.
# Strict: unknown keys are errors. Run: make cubic
seed: 53101
n_jobs: 2
backend: loky
n_surfaces: 2000
chunk: 500
valences: [3, 4, 5, 6, 7, 8, 9, 10]
levels: [0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125, 0.0009765625]  # l1 = 2^-3 .. 2^-10
fit_levels: 5
min_order: 0.5
linear_band: [0.75, 1.25]
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max]
surfaces: [quadratic, cubic]
quadratic_scale: 1.0
cubic_scale: 1.0
