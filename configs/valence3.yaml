# Regular vertices of valence 3 (the paper's open problem): every scheme, G5's 0/0, leading-order ambiguity of K.
# Strict: unknown keys are errors. Run: make valence3
seed: 30303
n_jobs: 2
backend: loky
n_surfaces: 4000
chunk: 1000
levels: [0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125, 0.0009765625]  # l1 = 2^-3 .. 2^-10
fit_levels: 5
min_order: 0.5
surfaces: [quadratic, cubic]
quadratic_scale: 1.0
cubic_scale: 1.0
ambiguity:
  n_patches: 500
  n_starts: 64
  max_iter: 60
sphere:                 # G5 on the unit sphere: regular, near-regular (small delta), irregular (delta = 1) valence-3 rings
  n_rings: 4000         # rings per perturbation, at every level (the l1 values as eta)
  perturbations: [0.0, 0.001, 0.01, 0.1, 1.0]
  scaled_perturbations: [1, 2]   # delta = eta^q: rings regular up to O(eta^q)
  N: [1000, 4000, 16000, 64000]   # random spheres (Table 2's meshes): their valence-3 vertices
  trials: 4
