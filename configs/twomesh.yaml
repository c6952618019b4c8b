# Borrelli et al.'s two-valence method: K, |H|, k_min, k_max from two regular rings (valences n1 != n2, neither 4).
# Strict: unknown keys are errors. Run: make twomesh
seed: 22022
n_jobs: 2
backend: loky
M: 2000
chunk: 500
pairs: [[3, 5], [3, 7], [5, 6], [5, 7], [5, 8], [6, 8], [7, 9]]
levels: {coarsest: 0.125, n_levels: 8, ratio: 0.5}   # l1 = 2^-3 .. 2^-10 by halving
fit: {n_finest: 5, min_order: 0.5}   # power-law fit over the 5 finest levels; order >= min_order converges
surfaces: [quadratic, cubic]
schemes: [G5, H1, k_min, k_max]   # one-ring schemes compared on each ring (s@n); any registered name
coefficients: {scale: 1.0, cubic_scale: 1.0}
# Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
# (curvature.sampling.regular_patch), never on a lone fan;
# 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
patch_rings: 6
