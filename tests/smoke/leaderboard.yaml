# Smoke config of `make leaderboard` (tests/harness/test_make_targets.py): seconds, not a result.
# One scheme of each peer library (libigl, trimesh, VTK, MeshLab, gpytoolbox, robust-laplacian), one slow one, one
# tuning: entry.
seed: 20260101
n_jobs: 1
backend: sequential
schemes: [G2, G4_mixed, H1, k_max_signed, igl_K_mixed, igl_quadric_K, trimesh_ball_K, vtk_K, meshlab_H, gpy_H, robust_H]
slow: [igl_quadric_K]
slow_max_N: 200
regular: {valences: [6], M: 12, levels: {n_levels: 3}}
sphere: {N: [100, 200], trials: 1}
ellipsoid: {N: [100, 200]}
torus: {N: [100, 200]}
noise: {N: [100, 200], powers: [2], c: [0.5]}
fit: {n_finest: 2}
speed: {N: 1000, pilot_N: 200, budget_s: 1.0}
tuning:
  - factory: "curvature.peers:make_igl_quadric"
    grid: [2]
