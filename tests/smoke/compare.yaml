# Smoke config of `make compare` (tests/harness/test_make_targets.py): seconds, not a result.
# The smoke configs of the three targets (no committed results match them: the references are recomputed).
schemes: ["examples.quadric_fit:quadric_K"]
targets: [table1, table2]   # the leaderboard protocols: tests/harness/test_scorecard.py (CPU budget of the smoke runs)
table1: tests/smoke/table1.yaml
table2: tests/smoke/table2.yaml
leaderboard: tests/smoke/leaderboard.yaml
references: results
reuse: true
n_jobs: 1
backend: sequential
scheduler: null
