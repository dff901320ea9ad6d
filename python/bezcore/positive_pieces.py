"""Control points that hold a rational tensor patch whose weights are not all positive.

A rational patch lies in the convex hull of its control points only when every weight is
positive. The evaluator also takes nets with zero or negative weights whose weight function
stays positive on the domain (docs/LIMITS.md); their surface can leave the box of their
Euclidean control points (a bicubic with an inner weight of -1 goes well past it, and a zero
weight has no Euclidean point at all). Cutting such a net in halves by de Casteljau, in
homogeneous coordinates, gives pieces whose weights approach the weight function's values, so
they turn positive, and the pieces' control points then hold the surface."""
from __future__ import annotations

import numpy as np

from .errors import EvaluationError

#: Halvings in each direction at most: the evaluator's own test halves both directions 6 times
#: (v, then u, as here), so nets it takes have pieces of one sign by then.
MAX_DEPTH = 6


def _halves(nets, axis):
    """De Casteljau at 1/2 along `axis` (1: u, 2: v) of nets (K, m+1, n+1, 4): (left, right)."""
    t = np.moveaxis(nets, axis, 0)
    n = t.shape[0] - 1
    left, right = [t[0]], [t[n]]
    for r in range(1, n + 1):
        t = (t[:-1] + t[1:]) * 0.5
        left.append(t[0])
        right.append(t[-1])
    return (np.moveaxis(np.stack(left), 0, axis), np.moveaxis(np.stack(right[::-1]), 0, axis))


def hull_points(net, patch=0):
    """Euclidean points (N, 3) whose convex hull holds the rational tensor patch `net`
    ((m+1, n+1, 4), homogeneous): its own when every weight is positive, else those of the
    pieces with positive weights that halving it gives. EvaluationError when the weight
    function vanishes or changes sign on the domain (as the evaluator says)."""
    net = np.asarray(net, np.float64)
    if net[0, 0, 3] < 0:
        # a weight function negative on the domain: the same surface as its negative (one that
        # changes sign is refused below; a corner's weight tells the sign of any other)
        net = -net
    done, todo = [], net[None]
    for depth in range(MAX_DEPTH + 1):
        positive = np.all(todo[..., 3] > 0, axis=(1, 2))
        done.append(todo[positive])
        todo = todo[~positive]
        if len(todo) == 0:
            break
        # still a zero or negative weight after the last halving, or a piece of the other sign
        if depth == MAX_DEPTH or np.any(np.all(todo[..., 3] < 0, axis=(1, 2))):
            raise EvaluationError(f"patch {patch}: the rational weight vanishes or changes sign inside the domain")
        todo = np.concatenate([h for half in _halves(todo, 2) for h in _halves(half, 1)])
    pieces = np.concatenate(done).reshape(-1, 4)
    return pieces[:, :3] / pieces[:, 3:]
