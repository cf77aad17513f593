"""Nonlinear model predictive control: the baseline a user would pick instead of the ERG."""

from drake_nav.nmpc.halfplanes import ConvexPieces, convex_pieces
from drake_nav.nmpc.problem import NmpcParameters, NmpcProblem, NmpcSolution, rollout, shifted

__all__ = [
    "ConvexPieces",
    "NmpcParameters",
    "NmpcProblem",
    "NmpcSolution",
    "convex_pieces",
    "rollout",
    "shifted",
]
