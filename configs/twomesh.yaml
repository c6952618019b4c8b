# Borrelli et al.'s two-valence method: K, |H|, k_min, k_max from two regular rings (valences n1 != n2, neither 4).
# Strict: unknown keys are errors. Run: make twomesh
seed: 22022
n_jobs: 2
backend: loky
n_surfaces: 2000
chunk: 500
pairs: [[3, 5], [3, 7], [5, 6], [5, 7], [5, 8], [6, 8], [7, 9]]
levels: [0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125, 0.0009765625]  # l1 = 2^-3 .. 2^-10
fit_levels: 5
min_order: 0.5
surfaces: [quadratic, cubic]
schemes: [G5, H1, k_min, k_max]   # one-ring schemes compared on each ring (s@n); any registered name
quadratic_scale: 1.0
cubic_scale: 1.0
