# Table 2 at scale: random spheres up to N = 10^6 vertices (make table2-large).
# python -m experiments.paper.table2 --config configs/table2_large.yaml --out results/table2_large
# Shows the asymptotic orders that N <= 5000 cannot; N = 5000 links to the paper's last row.
N:      [5000, 10000, 30000, 100000, 300000, 1000000]
trials: [10,   10,    5,     5,      3,      2]       # one entry per N
seed: 20260101
schemes: [G1, G2, G3, G4, G4_mixed, G5, H1]
published: configs/published/table2.yaml
figure_scheme: G2
figure_max_n: 0                    # no triangulation figure (10^6 faces are not drawable)
fit: {n_finest: 3}
g5_starts: true                    # G5 with every ring start (g5_starts.csv)
n_jobs: 2
backend: loky
scheduler: null
