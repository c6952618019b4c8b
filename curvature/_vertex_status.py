"""The vertex statuses of a mesh (:class:`VertexStatus`): why a vertex's curvature is undefined."""

from __future__ import annotations

import numpy as np

from .rings import DEGENERACY, RingStatus, StatusFlags

__all__ = ["VertexStatus"]


class VertexStatus(StatusFlags):
    """Why a vertex's curvature is undefined (bit flags, ``OK`` = 0).

    ``BOUNDARY``: the faces around the vertex form an open fan (an incident
    edge has a single face).
    ``NON_MANIFOLD``: an incident edge has more than two faces, or the faces
    around the vertex form more than one fan.
    ``UNREFERENCED``: no face uses the vertex.
    ``DEGENERATE``: the closed one-ring exists but its curvature is undefined;
    the reason is one of the next flags.
    ``ZERO_EDGE``, ``DEGENERATE_TRIANGLE``: the :class:`RingStatus` reason of
    the ring (coincident points; a flat / zero-area triangle).
    ``LOW_VALENCE``: a closed fan of fewer than three faces (e.g. two faces
    glued along all their edges).
    ``SCALE_RANGE``: the ring's edge lengths span more than double precision
    holds (with ``DEGENERATE``).

    The next four are not ``DEGENERATE``: they make only the schemes of one
    denominator NaN (the :class:`RingStatus` flags of the same names):
    ``NONPOSITIVE_AREA`` (``S_p <= 0``: G2, G3, G4, H1, H1_signed, G5, principal
    curvatures), ``NONPOSITIVE_MIXED_AREA`` (G4_mixed, H_mixed),
    ``G5_ILL_CONDITIONED`` (G5 and the principal curvatures), and
    ``AREA_ILL_CONDITIONED`` (``S_p`` far from the ring's area, below
    ``AREA_RTOL`` or above ``1 / AREA_RTOL`` times it: the schemes of
    ``NONPOSITIVE_AREA``).  ``OVERFLOW``: a scheme asked for gave ``+-inf``
    (beyond double precision) at a usable vertex; the value stays ``inf``.
    """

    OK = 0
    BOUNDARY = 1
    NON_MANIFOLD = 2
    UNREFERENCED = 4
    DEGENERATE = 8
    ZERO_EDGE = 16
    DEGENERATE_TRIANGLE = 32
    LOW_VALENCE = 64
    NONPOSITIVE_AREA = 128
    NONPOSITIVE_MIXED_AREA = 256
    G5_ILL_CONDITIONED = 512
    SCALE_RANGE = 1024
    AREA_ILL_CONDITIONED = 2048
    OVERFLOW = 4096

    @classmethod
    def from_ring_status(cls, code: np.ndarray) -> np.ndarray:
        """Map :class:`RingStatus` codes ``(M,)`` to vertex codes ``(M,)`` uint16.

        ``NONFINITE`` cannot occur on a validated mesh; it maps to plain
        ``DEGENERATE``.
        """
        code = np.asarray(code)
        out = np.where(code & DEGENERACY, cls.DEGENERATE, 0)
        for flag in ("ZERO_EDGE", "DEGENERATE_TRIANGLE", "SCALE_RANGE", "NONPOSITIVE_AREA", "NONPOSITIVE_MIXED_AREA",
                     "G5_ILL_CONDITIONED", "AREA_ILL_CONDITIONED", "OVERFLOW"):
            out |= np.where(code & RingStatus[flag], cls[flag], 0)
        return out.astype(np.uint16)


#: Vertex flags that make every scheme NaN (the denominator flags concern single schemes).
_UNUSABLE = (VertexStatus.BOUNDARY | VertexStatus.NON_MANIFOLD | VertexStatus.UNREFERENCED | VertexStatus.DEGENERATE)
