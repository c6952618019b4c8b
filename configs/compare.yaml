# make compare SCHEMES="mymod:fn ...": new schemes against the paper, the built-ins and the peers (scorecard.md).
# python -m experiments.studies.compare --config configs/compare.yaml --out runs/compare --schemes mymod:fn ...
# Every key is checked (experiments/studies/compare.py Config); SCHEMES= replaces `schemes`.
schemes: ["examples.quadric_fit:quadric_K"]   # the new schemes (registered names or package.module:function)
targets: [table1, table2, leaderboard]        # the protocols they run through
table1: configs/table1.yaml                   # each target's own config, only its schemes replaced
table2: configs/table2.yaml
leaderboard: configs/leaderboard.yaml
# Top-level keys of a target's config replaced here (checked by that target's model).  Table 1 runs at M = 1000
# coefficient vectors instead of the paper's 10^4, without the symmetry check and the level scan (they concern
# the built-ins' published cells): a mesh-level scheme runs on patch_rings-ring patches (~130-210 vertices per
# sample), and this keeps two new schemes within 3 minutes.  `make table1 SCHEMES=...` runs the full size.
# The references are then recomputed at this size in the same run (their committed numbers are at M = 10^4).
overrides:
  table1: {M: 1000, chunk: 250, symmetry_check: {enabled: false}, level_scan: {enabled: false}}
references: results     # committed results: the reference schemes' numbers are reused when config and seed match
reuse: true             # false: recompute the references too
n_jobs: 2               # passed to every target (the numbers do not depend on it)
backend: loky
scheduler: null
