"""The chapter's own discretization (eq. 14.76-14.79 as printed), kept to reproduce it.

Unknowns: the floating times ``tau_i``; at every node the printed stencil (eq. 14.77)
gives the acceleration from ``(tau_{i-1}, tau_i)``, with the rest ghosts of eq. 14.78-14.79.
The passes (:mod:`ftsolver._chapter_kernel`) saturate an actuator at every node.  The
printed stencil under-estimates the acceleration for unequal floating times (docs/method.md, "The printed equations"):
the motion it times is faster than the limits allow, which :meth:`Result.verify` reports.
The default formulation is :mod:`ftsolver._reach`.
"""

from __future__ import annotations

import numpy as np

from . import _chapter_kernel as K

MESSAGES = {
    K.FAIL_END: "the end cannot be held at rest (node {node}) under the printed stencil",
    K.FAIL_BACKWARD: "no speed at node {node} can still be brought to rest under the printed stencil",
    K.FAIL_START: "the motion cannot start at node 0 under the printed stencil",
    K.FAIL_FORWARD: "the printed stencil's forward sweep found no admissible floating time at node {node}",
    K.FAIL_CHECK: "the final rest node is violated after the printed stencil's forward sweep",
}
_STENCIL = 1


def _differences(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """d+ and d- at every node, with the rest ghosts of eq. 14.78."""
    Dp = np.empty_like(q)
    Dm = np.empty_like(q)
    Dp[:-1] = q[1:] - q[:-1]
    Dp[-1] = q[-2] - q[-1]
    Dm[1:] = q[1:] - q[:-1]
    Dm[0] = q[0] - q[1]
    return Dp, Dm


def _coefficients(system, q: np.ndarray) -> np.ndarray:
    """Path-only coefficients of the node forces, shape (s+2, n, 12) (see _chapter_kernel)."""
    Dp, Dm = _differences(q)
    M = np.asarray(system.mass_matrix(q), float)
    aP = np.einsum("nij,nj->ni", M, Dp)
    aM = np.einsum("nij,nj->ni", M, Dm)
    zero = np.zeros_like(q)
    g0 = np.asarray(system.bias_forces(q, zero), float)

    def even_odd(v):
        bp = np.asarray(system.bias_forces(q, v), float)
        bm = np.asarray(system.bias_forces(q, -v), float)
        return 0.5 * (bp + bm) - g0, 0.5 * (bp - bm)

    cPP, dP = even_odd(Dp)
    cMM, dM = even_odd(Dm)
    cS, dS = even_odd(Dp + Dm)
    cPM = cS - cPP - cMM
    cf = np.asarray(system.coulomb(q), float)
    sgn = np.where(np.sign(Dp) == np.sign(Dm), np.sign(Dp), 0.0)
    sgn[0] = np.sign(Dp[0])
    sgn[-1] = np.sign(Dm[-1])
    return np.ascontiguousarray(
        np.stack([aP, aM, cPP, cPM, cMM, dP, dM, g0, cf, sgn, Dp, Dm], -1), dtype=float
    )


def _basin(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ratios ``u/p`` bounding the search at every node (the basin of Example 382),
    located numerically for the printed stencil."""
    ds = np.linalg.norm(np.diff(q, axis=0), axis=1)
    delta = np.ones(len(q))
    delta[1:-1] = ds[:-1] / ds[1:]
    rmin = np.empty_like(delta)
    rmax = np.empty_like(delta)
    r = np.geomspace(1e-3, 1e3, 20001)
    key = np.round(delta, 6)
    for d in np.unique(key):
        fwd = r**2 * (r - d) / ((r**2 + 1) * (r + 1))  # p = 1, u = r
        p = 1.0 / r
        bwd = p**2 * (1 - d * p) / ((1 + p**2) * (1 + p))  # u = 1, p = 1/r
        rmin[key == d] = r[np.argmin(fwd)]
        rmax[key == d] = r[np.argmax(bwd)]
    return rmin, rmax


def chapter_floating_times(system, q: np.ndarray, cuts) -> tuple[int, str, np.ndarray]:
    """Floating times of the printed stencil over the rest-to-rest pieces ``cuts``.

    Returns ``(status, message, tau)``; status 0 on success.
    """
    lim = np.asarray(system.limits, float)
    taus = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        qq = q[a:b + 1]
        N, n = qq.shape
        C = _coefficients(system, qq)
        lo = np.ascontiguousarray(np.broadcast_to(lim[:, 0], (N, n)))
        hi = np.ascontiguousarray(np.broadcast_to(lim[:, 1], (N, n)))
        rmin, rmax = _basin(qq)
        U = np.zeros(N - 1)
        Ubar = np.zeros(N - 1)
        status, node = K.run_passes(C, lo, hi, rmin, rmax, _STENCIL, U, Ubar)
        if status != K.OK:
            return int(status), MESSAGES[status].format(node=a + node), np.full(len(q) - 1, np.nan)
        taus.append(1.0 / U)
    return 0, "", np.concatenate(taus)
