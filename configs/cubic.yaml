# Regular vertices (Section 7, eq:lk) on quadratic vs cubic patches, valences 3..10.
# Strict: unknown keys are errors. Run: make cubic
seed: 53101
n_jobs: 2
backend: loky
M: 2000
chunk: 500
valences: [3, 4, 5, 6, 7, 8, 9, 10]
levels: {coarsest: 0.125, n_levels: 8, ratio: 0.5}   # l1 = 2^-3 .. 2^-10 by halving
fit: {n_finest: 5, min_order: 0.5}   # power-law fit over the 5 finest levels; order >= min_order converges
linear_band: [0.75, 1.25]
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max]
surfaces: [quadratic, cubic]
coefficients: {scale: 1.0, cubic_scale: 1.0}   # a20, a11, a02 ~ U(-scale, scale); cubic ones ~ U(-cubic_scale, cubic_scale)
# Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
# (curvature.sampling.regular_patch), never on a lone fan;
# 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
patch_rings: 6
