# Regular vertices of valence 3 (the paper's open problem): every scheme, G5's 0/0, leading-order ambiguity of K.
# Strict: unknown keys are errors. Run: make valence3
seed: 30303
n_jobs: 2
backend: loky
M: 4000
chunk: 1000
levels: {coarsest: 0.125, n_levels: 8, ratio: 0.5}   # l1 = 2^-3 .. 2^-10 by halving
# G5_cyclic: G5 with the cyclic reading phi_{n+1} = phi_1 (README, "G5's convention"); the readings differ here.
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max, G5_cyclic]
fit: {n_finest: 5, min_order: 0.5}   # power-law fit over the 5 finest levels; order >= min_order converges
surfaces: [quadratic, cubic]
coefficients: {scale: 1.0, cubic_scale: 1.0}
ambiguity:
  M: 500               # patches whose leading-order ring is inverted
  n_starts: 64
  max_iter: 60
sphere:                 # G5 on the unit sphere: regular, near-regular (small delta), irregular (delta = 1) valence-3 rings
  M: 4000               # rings per perturbation, at every level (the l1 values as eta)
  perturbations: [0.0, 0.001, 0.01, 0.1, 1.0]
  scaled_perturbations: [1, 2]   # delta = eta^q: rings regular up to O(eta^q)
  N: [1000, 4000, 16000, 64000]   # random spheres (Table 2's meshes): their valence-3 vertices
  trials: 4
# Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
# (curvature.sampling.regular_patch (polar rings at n = 3)), never on a lone fan;
# 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
patch_rings: 6
