# Theorem 4.1: valence-6 parallelogram rings on random smooth graph surfaces, r -> 0.
# Strict: unknown keys are errors. Run: make theorem41
seed: 41041
n_jobs: 2
backend: loky
n_surfaces: 4000
chunk: 1000
levels: [0.25, 0.125, 0.0625, 0.03125, 0.015625, 0.0078125, 0.00390625, 0.001953125, 0.0009765625]  # 2^-2 .. 2^-10
fit_levels: 5
min_order: 0.5
claimed_order: 2.0  # Theorem 4.1: G1, G3 = K + O(r^2)
order_tol: 0.2      # findings: 'the theorem holds' if both fitted orders are >= claimed_order - order_tol
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max]
surface:            # coefficients ~ U(-s, s) per degree; gradient != 0 tilts the tangent plane
  gradient: 0.5
  quadratic: 1.0
  cubic: 1.0
  quartic: 1.0
ring:               # u_2 = a (cos theta, sin theta)
  a: [0.6, 1.6]
  theta_deg: [50.0, 130.0]
