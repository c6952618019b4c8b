# Table 2 of Z. Xu & G. Xu, "Discrete Schemes for Gaussian Curvature and Their
# Convergence" (Section 7, second part), transcribed exactly as printed:
# "The asymptotic error eps^(i) over a sphere with very irregular connectivity."
#
# N     number of vertices of the random triangulation of the unit sphere
# eta   mean edge length (printed with 3 decimals)
# eps1, eps2, eps4, eps5: mean over vertices of |G^(j)(p_i) - 1| for G1, G2, G4, G5
# epsH  the same for the mean-curvature scheme H1 (eq:dism), |H1 - 1|
# (the paper prints no eps3).  Values are as printed (4 significant digits), quoted so that nothing is
# reformatted; the shape is that of every published table (experiments/paper/published.py).
# columns: which scheme each printed column reports (registered scheme names);
# also_compare: schemes compared with a column as well (G4_mixed with eps4: is the
# paper's G4 the mixed-area one?; G5_cyclic with eps5: the other reading of
# G5's phi_{n+1}).  Every other scheme run is compared with the best
# published scheme estimating the same quantity.
key: N
quantities: [eta]
source: "Z. Xu and G. Xu, Discrete Schemes for Gaussian Curvature and Their Convergence, Table 2"
columns: {eps1: G1, eps2: G2, eps4: G4, eps5: G5, epsH: H1}
also_compare: {G4_mixed: eps4, G5_cyclic: eps5}
caption: "The asymptotic error eps^(i) over a sphere with very irregular connectivity."
rows:
  - {N: 30,   eta: "0.710", eps1: "3.798e-01", eps2: "1.905e-01", eps4: "1.905e-01", eps5: "2.126e-01", epsH: "2.840e-02"}
  - {N: 100,  eta: "0.383", eps1: "3.517e-01", eps2: "5.480e-02", eps4: "5.480e-02", eps5: "1.192e-01", epsH: "1.301e-02"}
  - {N: 400,  eta: "0.196", eps1: "2.673e-01", eps2: "1.280e-02", eps4: "1.280e-02", eps5: "1.730e-02", epsH: "2.600e-03"}
  - {N: 1300, eta: "0.109", eps1: "2.812e-01", eps2: "3.801e-03", eps4: "3.801e-03", eps5: "6.500e-03", epsH: "7.540e-04"}
  - {N: 5000, eta: "0.056", eps1: "2.669e-01", eps2: "9.648e-04", eps4: "9.648e-04", eps5: "2.703e-03", epsH: "1.893e-04"}
