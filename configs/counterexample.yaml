# Section 6 counterexample: z = x^2 + c x y + y^2, valence-4 ring q = (+-r, 0), (0, +-r).
# Strict: unknown keys are errors. Run: make counterexample
c_values: [-3.0, -2.75, -2.5, -2.25, -2.0, -1.75, -1.5, -1.25, -1.0, -0.75, -0.5, -0.25, 0.0,
           0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75, 3.0]
r: 1.0e-3                       # ring radius of summary.csv
levels: {coarsest: 0.25, n_levels: 11, ratio: 0.5}   # r = 2^-2 .. 2^-12 by halving, the r -> 0 limit
schemes: [G1, G2, G3, G4, G4_mixed, G5]
# Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
# (the 4-8 lattice of the valence-4 ring, curvature.sampling.lattice_patch), never on a lone fan;
# 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
patch_rings: 6
