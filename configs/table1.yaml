# make table1: the paper's Table 1 (Section 7) at regular vertices.
# Every key is checked (experiments/paper/table1.py Config); an unknown key is an error.

# Valences n of the regular vertex (the paper has 4..8).
valences: [3, 4, 5, 6, 7, 8, 9, 10]
# Schemes: registered names or package.module:function (make table1 SCHEMES="..." replaces the list);
# each is compared with Scheme.truth of what it estimates (K for G1..G5, |H| for H1).
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1]
# Number of random coefficient vectors a = (a20, a11, a02) (the paper: 10^4).
M: 10000
# Coefficient vectors per task (each task draws its own a's from its own derived seed,
# so the numbers do not depend on n_jobs or the backend).
chunk: 2500
# The paper does not say how a is drawn.  Default: independent uniform on
# [-10, 10], chosen so that the published valence-4 cells G2/G4/G5 (whose limit
# is exactly E[a11^2]) are matched: E[a11^2] = 100/3 = 33.33, paper 33.57.
# comparison.md also shows U[0, s] and N(0, s^2), each calibrated on the n = 4 G2 cell.
# family: uniform | uniform_positive (on [0, scale]) | normal (sd = scale); cubic_scale: the cubic terms' scale.
coefficients: {family: uniform, scale: 10.0, cubic_scale: 10.0}
# The paper's pure quadratic patch, or `cubic` adding a30 x^3 + ... + a03 y^3
# drawn from the same family with scale coefficients.cubic_scale.
surface: quadratic
# l1 = coarsest * ratio^k, k = 0 .. n_levels-1  (1/8 down to 2^-12 by halving).
levels: {coarsest: 0.125, n_levels: 10, ratio: 0.5}
# Mesh-level schemes (f(V, F) -> (nV,), e.g. libigl's quadric fit) run on patches of this many rings
# around each regular vertex (curvature.sampling.regular_patch: its one-ring is exactly the paper's ring),
# never on a lone fan. 6 = one more than libigl's quadric radius (5 rings); a normal-based scheme needs 2.
# A guard compares k with 2k rings on a subsample and warns if a scheme depends on more (at most 16).
patch_rings: 6
# Power-law fit over the n_finest smallest eta; order >= min_order counts as convergent.
fit: {n_finest: 4, min_order: 0.5}
# A second, smaller run on the other surface (cubic if the main one is quadratic)
# to test the parity argument: even orders only on pure quadratic patches.
symmetry_check: {enabled: true, M: 2000, cubic_scale: 10.0}
# Each coefficient family, calibrated on the n = 4 G2 cell, on twice the levels: does any (family, l1) give both
# printed differences of the n = 4 row (n4_row.csv), and how the n = 5, 7, 8 ratios move before convergence.
level_scan: {enabled: true, M: 4000}
# The published numbers.
published: configs/published/table1.yaml
# Published cells that were used to choose `coefficients` above: they agree by
# construction, so their verdict is "calibration cell", not "reproduced".
calibration_cells: ["4:G2", "4:G4", "4:G5"]
seed: 20260101
n_jobs: 2
backend: loky       # loky | threading | sequential | dask (with scheduler); numbers are identical for every backend
scheduler: null
