# Smoke config of `make leaderboard` (tests/harness/test_make_targets.py): seconds, not a result.
# Also the run tests/harness/test_leaderboard.py reads (the session's shared smoke run): one scheme of each peer library
# (libigl, trimesh, VTK, MeshLab, gpytoolbox, robust-laplacian), the adapters that equal a built-in (igl_K_mixed,
# igl_H, vtk_K, meshlab_meyer_K, gpy_H), the signed H and k_max, one slow scheme (run at slow_max_N only), two
# tuning: families (one grid value the default itself).
seed: 20260101
n_jobs: 1
backend: sequential
schemes: [G2, G4_mixed, H1_signed, k_max_signed, igl_K_mixed, igl_H, igl_quadric_k_min, trimesh_ball_K, vtk_K,
          meshlab_H, meshlab_meyer_K, gpy_H, robust_H]
slow: [igl_quadric_k_min, igl_quadric_r2_k_min]
slow_max_N: 100
regular: {valences: [5, 6], M: 12, levels: {n_levels: 3}}
sphere: {N: [100, 200], trials: 1}
ellipsoid: {N: [100, 200]}
torus: {N: [100, 200]}
noise: {N: [100, 200], powers: [2], c: [0.5]}
fit: {n_finest: 2}
speed: {N: 1000, pilot_N: 200, budget_s: 1.0}
tuning:
  - factory: "curvature.peers:make_igl_quadric"
    grid: [2, 5]
  - factory: "curvature.peers:make_trimesh_ball"
    grid: [{fraction: 0.2}]
