# Table 2 of Xu & Xu (Section 7): random triangulations of the unit sphere.
# python -m experiments.paper.table2 --config configs/table2.yaml --out results/table2   (make table2)
N: [30, 100, 400, 1300, 5000]      # numbers of vertices, as in the paper
trials: 100                        # independent meshes per N (or a list, one per N); the paper shows one
bootstrap: {resamples: 2000, level: 0.95}   # seeded interval of the mean over trials (summary.csv ci_low/ci_high)
tail_fraction: 0.001               # heavy-tail study: eps with the worst 0.1 % of the pooled vertices removed
seed: 20260101                     # master seed; trial t of size N: derive_seeds(seed, trials, salt=(N,))[t]
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1, G5_cyclic]   # registered names or package.module:function
published: configs/published/table2.yaml   # the paper's numbers (null: no comparison)
figure_scheme: null                # triangulations.png coloured by |G - 1| of this scheme (null: G2 if run, else the first)
figure_max_n: 5000                 # draw trial 0 of every N <= this (paper's Fig. 3)
fit: {n_finest: 3}                 # the "finest" order fit over the 3 largest N
g5_starts: null                    # G5 with every ring start (g5_starts.csv); null: whenever G5 is run
g5_starts_trials: 20               # ... on the first 20 trials of each N (null: all; the study costs 3x a trial)
replicate_seed: 20260102           # every trial again with this master seed: which figures are stable (seeds.csv)
voronoi_check_max_n: 5000          # defect = spherical Voronoi area, checked on trial 0 of every N <= this
n_jobs: 2
backend: loky                      # loky | threading | sequential | dask
scheduler: null                    # dask scheduler address (backend: dask); null = local cluster
