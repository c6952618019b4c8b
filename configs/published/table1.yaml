# Table 1 of Z. Xu & G. Xu, "Discrete Schemes for Gaussian Curvature and Their
# Convergence" (Section 7): "The asymptotic maximal error eps^(i)(n)", M = 10^4,
# regular vertices of valence n on z = a20 x^2 + a11 x y + a02 y^2.
# Transcribed exactly as printed (strings, so nothing is reformatted).  A plain
# number is a constant (non-vanishing) asymptotic error; "<number> eta" is the
# paper's mark for an error that tends to zero like C eta.
# The paper prints no column for G3 (identical to G2, Section 4), G4_mixed or H1.
source: "Xu & Xu, Discrete Schemes for Gaussian Curvature and Their Convergence, Table 1"
columns: {"eps^(1)": G1, "eps^(2)": G2, "eps^(4)": G4, "eps^(5)": G5}
table:
  4: {G1: "4.6016e+01", G2: "3.3571e+01", G4: "3.3570e+01", G5: "3.3593e+01"}
  5: {G1: "8.2000e+00", G2: "9.3792e+00", G4: "9.3792e+00", G5: "4.1631e+01 eta"}
  6: {G1: "1.2226e+01 eta", G2: "1.2903e+01 eta", G4: "1.2903e+01 eta", G5: "1.1488e+01 eta"}
  7: {G1: "3.8464e+00", G2: "4.5783e+00", G4: "4.5783e+00", G5: "9.0676e-01 eta"}
  8: {G1: "5.8387e+00", G2: "7.7628e+00", G4: "7.7628e+00", G5: "6.5630e+01 eta"}
