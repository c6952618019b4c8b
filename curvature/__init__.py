"""curvature: discrete Gaussian- and mean-curvature schemes for triangle meshes.

Implements every scheme of Z. Xu and G. Xu, "Discrete Schemes for Gaussian
Curvature and Their Convergence" (G1-G5, H1, principal curvatures) on batches
of one-rings (:func:`ring_curvature`).
"""

from .rings import DEGENERATE_SIN, SCHEMES, RingGeometry, RingStatus, ring_curvature, ring_status

__all__ = ["SCHEMES", "RingStatus", "RingGeometry", "ring_curvature", "ring_status", "DEGENERATE_SIN"]
__version__ = "0.1.0"
