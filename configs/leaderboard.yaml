# make leaderboard: the paper's schemes and the estimators of libigl, trimesh, VTK and MeshLab
# (curvature.peers) on the same five protocols, and their speed on a 10^6-vertex sphere.
# python -m experiments.studies.leaderboard --config configs/leaderboard.yaml --out results/leaderboard
# Every key is checked (experiments/studies/leaderboard.py Config); --schemes replaces `schemes`.
seed: 20260101          # Table 2's master seed: sphere trial t of size N is Table 2's mesh
n_jobs: 2
backend: loky           # loky | threading | sequential | dask
scheduler: null
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, k_min, k_max, H1_signed, H_mixed, k_min_signed, k_max_signed,
          igl_K_mixed, igl_H, igl_quadric_K, igl_quadric_H, igl_quadric_k_min, igl_quadric_k_max,
          trimesh_ball_K, trimesh_ball_H, vtk_K, vtk_H, meshlab_K, meshlab_H,
          meshlab_taubin_K, meshlab_taubin_H, meshlab_nc_K, meshlab_nc_H,
          meshlab_apss_K, meshlab_apss_H, meshlab_meyer_K, meshlab_meyer_H, gpy_K_mixed, gpy_H, robust_H]
# Registered but not listed: meshlab_pca_K / _H (MeshLab's PCA method: its values are not curvatures, about -1500
# for H on the unit sphere at every size, and 21 s per valence on the regular protocol's fans; curvature.peers);
# meshlab_sdq_K / _H (scale-dependent quadric fit at its default scale, 10 % of the diagonal: ~600 vertices per fit
# at N = 20000, 6x the cost of the 2 % fit and less accurate; its 1 % and 2 % fits are in tuning: below).
# slow: (default: every registered scheme with slow=True, curvature.Scheme.slow) run only on meshes
# of at most slow_max_N vertices (accuracy protocols).
slow_max_N: 20000
protocols: [regular, sphere, ellipsoid, torus, noise]
regular:                # Table 1's regular vertices: a ~ U[-10, 10], l1 = 1/8 halving
  valences: [3, 4, 5, 6, 7, 8, 9, 10]
  M: 32       # patches per valence and level: mesh-level schemes see 6-ring patches (up to 211 vertices each)
  coefficients: {scale: 10.0}
  levels: {coarsest: 0.125, n_levels: 8, ratio: 0.5}
  # mesh-level schemes (every peer) run on patches of this many rings around each regular vertex
  # (curvature.sampling.regular_patch), never on lone fans; 6 = one more than libigl's quadric radius
  patch_rings: 6
sphere:                 # Table 2's random spheres, and larger ones
  N: [30, 100, 400, 1300, 5000, 20000, 100000]
  trials: [5, 5, 5, 5, 3, 2, 1]
ellipsoid:
  axes: [1.0, 1.5, 2.0]
  N: [1000, 4000, 16000, 64000]
  trials: 1
torus:
  R: 1.0
  r: 0.4
  N: [1000, 4000, 16000, 64000]
  trials: 1
noise:                  # radial noise sigma = c eta^p on random spheres (p = 0: noiseless)
  N: [1000, 4000, 16000, 64000]
  trials: 1
  powers: [2, 3]
  c: [0.5]
fit:
  n_finest: 4
  min_order: 0.5
speed:                  # seconds at N; a scheme predicted (from pilot_N) to exceed budget_s runs smaller, scaled to N
  N: 1000000
  pilot_N: 50000
  budget_s: 10.0        # 36 schemes: 30 s each made this protocol 400 s of the leaderboard's 621 s
  margin: 0.3           # ... predicted from the pilot at most margin x budget_s (linear predictions are optimistic:
                        # MeshLab's APSS took 4.9x its pilot's prediction at 10^6 vertices)
plot:
  regular_valence: 6
# Parameter sweeps (experiments/studies/leaderboard.py tuning_variants): a factory f(value) / f(**params) registers
# the scheme(s) for one parameter and returns their records; f() is the default.  Every variant runs on every
# protocol; leaderboard.md and tuning.csv show, per protocol, the default and the best variant (selected on the
# next-to-finest level, reported at the finest).  A user's scheme declares its grid the same way.
tuning:
  - factory: "curvature.peers:make_igl_quadric"        # radius: rings of the quadric fit (default 5; libigl
    grid: [2, 3, 4]                                     # replaces radius 1 by 2, so 1 is not a distinct value)
  - factory: "curvature.peers:make_trimesh_ball"       # factor: r = factor x mean edge length (default 2);
    grid: [1.0, 3.0, {fraction: 0.02}]                  # fraction: r = fraction x bounding-box diagonal
  - factory: "curvature.peers:make_meshlab_principal"  # method (default "Quadric Fitting"), scale in % of the diagonal
    grid: ["Taubin approximation", "Normal Cycles", {method: "Scale Dependent Quadric Fitting", scale: 1.0},
           {method: "Scale Dependent Quadric Fitting", scale: 2.0}]
  - factory: "curvature.peers:make_meshlab_apss"       # filterscale: a multiple of the local spacing (default 2)
    grid: [4.0]
