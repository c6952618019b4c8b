# experiments.studies.surfaces: pointwise errors of G1-G5, G4_mixed, H1 on random irregular
# meshes of two non-umbilic closed surfaces (see experiments/studies/surfaces.py).
seed: 20260601
n_jobs: 2
backend: loky
surfaces: [ellipsoid, torus]
N: [500, 1000, 2000, 5000, 10000, 20000, 50000]
trials: 3
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1]
area_uniform: true
ellipsoid:
  axes: [1.0, 1.5, 2.0]
torus:
  R: 1.0
  r: 0.4
fit:
  n_finest: 4
  min_order: 0.3
