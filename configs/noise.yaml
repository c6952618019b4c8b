# experiments.studies.noise: vertices displaced along the normal by N(0, sigma^2), sigma = c eta^p
# (see experiments/studies/noise.py). The noiseless case is always included.
seed: 20260602
n_jobs: 2
backend: loky
settings: [regular, sphere]
powers: [1, 2, 3]
c: [0.05, 0.5]
schemes: [G1, G2, G4, G5, H1]
regular:
  valences: [6, 7]
  M: 2000
  coefficients: {scale: 1.0}   # a20, a11, a02 ~ U(-scale, scale)
  levels: {coarsest: 0.125, n_levels: 8, ratio: 0.5}   # l1 = 2^-3 .. 2^-10 by halving
  displace_centre: true
  # Mesh-level schemes (f(V, F) -> (nV,)) run on patches of this many rings around each centre
  # (curvature.sampling.regular_patch, every vertex perturbed by the same noise law), never on a lone fan;
  # 6 = one more than libigl's quadric radius. A guard compares k with 2k rings (k <= 16).
  patch_rings: 6
sphere:
  N: [500, 1000, 2000, 5000, 10000, 20000]
  trials: 2
fit:
  n_finest: 4
  min_order: 0.3
  agree_tol: 0.35
