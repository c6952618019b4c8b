# make compare SCHEMES="mymod:fn ...": new schemes against the paper, the built-ins and the peers (scorecard.md).
# python -m experiments.studies.compare --config configs/compare.yaml --out runs/compare --schemes mymod:fn ...
# Every key is checked (experiments/studies/compare.py Config); SCHEMES= replaces `schemes`.
schemes: ["examples.quadric_fit:quadric_K"]   # the new schemes (registered names or package.module:function)
targets: [table1, table2, leaderboard]        # the protocols they run through
table1: configs/table1.yaml                   # each target's own config, only its schemes replaced
table2: configs/table2.yaml
leaderboard: configs/leaderboard.yaml
references: results     # committed results: the reference schemes' numbers are reused when config and seed match
reuse: true             # false: recompute the references too
n_jobs: 2               # passed to every target (the numbers do not depend on it)
backend: loky
scheduler: null
