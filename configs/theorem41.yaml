# Theorem 4.1: valence-6 parallelogram rings on random smooth graph surfaces, r -> 0.
# Strict: unknown keys are errors. Run: make theorem41
seed: 41041
n_jobs: 2
backend: loky
M: 4000
chunk: 1000
levels: {coarsest: 0.25, n_levels: 9, ratio: 0.5}   # r = 2^-2 .. 2^-10 by halving
fit: {n_finest: 5, min_order: 0.5}   # power-law fit over the 5 finest levels; order >= min_order converges
claimed_order: 2.0  # Theorem 4.1: G1, G3 = K + O(r^2)
order_tol: 0.2      # findings: 'the theorem holds' if both fitted orders are >= claimed_order - order_tol
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max]
coefficients:       # ~ U(-s, s) per degree; gradient != 0 tilts the tangent plane
  gradient: 0.5
  scale: 1.0         # quadratic
  cubic_scale: 1.0
  quartic_scale: 1.0
ring:               # u_2 = a (cos theta, sin theta)
  a: [0.6, 1.6]
  theta_deg: [50.0, 130.0]
# Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
# (the parallelogram lattice, curvature.sampling.lattice_patch), never on a lone fan;
# 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
patch_rings: 6
