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
  coeff_range: 1.0
  l1: [0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125, 0.0009765625]
  displace_centre: true
sphere:
  N: [500, 1000, 2000, 5000, 10000, 20000]
  trials: 2
fit:
  n_finest: 4
  converge_order: 0.3
  agree_tol: 0.35
