# make meshers: every registered scheme on the meshes users have (random hulls, marching cubes, gmsh, Loop
# subdivision, isotropic remeshing, a CAD-style grid) of three surfaces with exact curvature.
# python -m experiments.studies.meshers --config configs/meshers.yaml --out results/meshers
# Every key is checked (experiments/studies/meshers.py Config); --schemes replaces `schemes`.
seed: 20261219
n_jobs: 2
backend: loky             # loky | threading | sequential | dask
scheduler: null
surfaces: [sphere, ellipsoid, wobbly_torus]
families: [random, marching_cubes, gmsh, loop, remeshed, cad]
h: {coarsest: 0.2, n_levels: 4, ratio: 0.75}   # target edge lengths 0.2, 0.15, 0.1125, 0.084
loop_levels: [1, 2, 3, 4]  # subdivisions of the coarse mesh (42 / 50 vertices)
cad_aspect: 4.0            # cells 4 : 1 (long thin triangles)
trials: 1
# schemes: (default: every registered pointwise scheme: the built-ins and the peers of curvature.peers)
parallelogram_tol: 0.1     # delta <= 0.1: the ring meets Theorem 4.1's criterion (mesh_measures)
ellipsoid: {axes: [1.0, 1.5, 2.0]}
torus: {R: 1.0, r: 0.4, amplitude: 0.5}   # the wobbly torus: this torus plus 0.5 x curvature.implicit.WOBBLE
fit: {n_finest: 4, min_order: 0.5}
