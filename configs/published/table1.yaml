# Table 1 of Z. Xu & G. Xu, "Discrete Schemes for Gaussian Curvature and Their
# Convergence" (Section 7): "The asymptotic maximal error eps^(i)(n)", M = 10^4,
# regular vertices of valence n on z = a20 x^2 + a11 x y + a02 y^2.
# Transcribed exactly as printed (strings, so nothing is reformatted).  A plain
# number is a constant (non-vanishing) asymptotic error; "<number> eta" is the
# paper's mark for an error that tends to zero like C eta.
# The paper prints no column for G3 (identical to G2, Section 4), G4_mixed or H1.
# n     valence of the regular vertex
# eps1, eps2, eps4, eps5: the paper's eps^(1), eps^(2), eps^(4), eps^(5) (G1, G2, G4, G5)
# The shape is that of every published table (experiments/paper/published.py).
source: "Xu & Xu, Discrete Schemes for Gaussian Curvature and Their Convergence, Table 1"
caption: "The asymptotic maximal error eps^(i)(n)"
key: n
columns: {eps1: G1, eps2: G2, eps4: G4, eps5: G5}
rows:
  - {n: 4, eps1: "4.6016e+01", eps2: "3.3571e+01", eps4: "3.3570e+01", eps5: "3.3593e+01"}
  - {n: 5, eps1: "8.2000e+00", eps2: "9.3792e+00", eps4: "9.3792e+00", eps5: "4.1631e+01 eta"}
  - {n: 6, eps1: "1.2226e+01 eta", eps2: "1.2903e+01 eta", eps4: "1.2903e+01 eta", eps5: "1.1488e+01 eta"}
  - {n: 7, eps1: "3.8464e+00", eps2: "4.5783e+00", eps4: "4.5783e+00", eps5: "9.0676e-01 eta"}
  - {n: 8, eps1: "5.8387e+00", eps2: "7.7628e+00", eps4: "7.7628e+00", eps5: "6.5630e+01 eta"}
