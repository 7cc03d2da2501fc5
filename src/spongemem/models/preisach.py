"""Preisach-type ensemble: parallel Jenkins elements (Iwan / Prandtl-Ishlinskii model).

The surface under the indenter has one depth ``u`` (m).  It is held by a linear spring ``k0``
(N/m) and by ``M`` Jenkins elements in parallel, element j being a spring ``k_j`` (N/m) in series
with a Coulomb slider of threshold ``f_j = k_j r_j`` (N); ``r_j`` (m) is its slip displacement.
Element force ``g_j`` obeys ``|g_j| <= f_j`` and ``dg_j = k_j du`` while ``|g_j| < f_j``: each
element is a play (backlash) operator, so the ensemble is a Preisach model whose hysterons are
the play operators.  It has, exactly,

* return-point memory: a minor loop returns to the point where it left a branch;
* wiping-out: a new extremum beyond an earlier one erases that earlier extremum;
* Masing branches: from a reversal at (u_r, F_r) ``F = F_r +- 2 F_v(|u - u_r| / 2)`` while no
  earlier extremum is passed, with ``F_v(u) = k0 u + sum_j k_j min(u, r_j)`` the virgin curve.

Relation to the chain: the virgin curve fixes the ensemble, ``dF_v/du = k0 + sum_{r_j > u} k_j``,
so the stiffness density is ``-F_v''`` (Iwan 1967).  :meth:`PreisachModel.from_virgin_curve`
inverts a measured or simulated virgin curve (non-negative least squares on a grid of r_j).  A
chain with constant thresholds (``beta = 0``) and the whole punch in contact is a network of
linear springs and Jenkins sliders driven by one displacement; its loops follow Masing's rule
to a good approximation, so the inverted ensemble reproduces its loops (tests/test_models.py
measures how well).  With the compaction gain ``beta > 0`` the thresholds grow with depth,
Masing's rule fails, and the ensemble must be fitted to loops instead (``fit.fit_preisach``).

Contact only: the indenter pushes ``u`` down (``I > u`` drags it along); on withdrawal the
surface follows the indenter up its unloading branch while that force is positive, and where the
branch force reaches zero the contact is lost and the surface stays there (the residual dent).
"""
from __future__ import annotations

import numpy as np
from numba import njit
from scipy.optimize import nnls

from spongemem.errors import require


@njit(cache=True)
def _run_pi(path, state, g, k0, kj, fj):
    """Drive the ensemble; ``state = [u, I_prev, F_prev]`` and ``g`` updated in place."""
    u, I_prev, F_prev = state[0], state[1], state[2]
    M = kj.size
    F = np.empty(path.size)
    for n in range(path.size):
        I = path[n]
        if I == I_prev:
            F[n] = F_prev
            continue
        if I > u:                                    # pushed down: monotone loading
            for j in range(M):
                g[j] = min(g[j] + kj[j] * (I - u), fj[j])
            u = I
            Fn = k0 * u + g.sum()
        else:
            Fs = k0 * u + g.sum()
            Ft = k0 * I
            for j in range(M):
                Ft += max(g[j] + kj[j] * (I - u), -fj[j])
            if Fs <= 0.0:                            # surface at rest, out of contact
                Fn = 0.0
            elif Ft >= 0.0:                          # surface follows the indenter up
                for j in range(M):
                    g[j] = max(g[j] + kj[j] * (I - u), -fj[j])
                u = I
                Fn = Ft
            else:                                    # exact zero of the piecewise-linear branch
                b = np.empty(M)
                for j in range(M):
                    b[j] = u + (-fj[j] - g[j]) / kj[j]
                order = np.argsort(-b)
                top, Ftop = u, Fs
                slope = k0 + kj.sum()
                for j in range(M):
                    if b[order[j]] >= top:           # already slipping at the start
                        slope -= kj[order[j]]
                ustar = I
                for jj in range(M + 1):
                    bot = I if jj == M else max(b[order[jj]], I)
                    if jj < M and b[order[jj]] >= u:
                        continue
                    Fbot = Ftop - slope * (top - bot)
                    if Fbot <= 0.0:
                        ustar = top - Ftop / slope if slope > 0 else top
                        break
                    top, Ftop = bot, Fbot
                    if jj < M:
                        slope -= kj[order[jj]]
                for j in range(M):
                    g[j] = max(g[j] + kj[j] * (ustar - u), -fj[j])
                u = ustar
                Fn = 0.0
        I_prev, F_prev = I, Fn
        F[n] = Fn
    state[0], state[1], state[2] = u, I_prev, F_prev
    return F


def lognormal_elements(k_sum: float, r_med: float, sigma: float, n: int = 32):
    """Element stiffnesses (N/m) and slip displacements (m) for a log-normal density of r.

    ``n`` elements at log-spaced ``r_j`` over +-3 sigma around ``r_med``, weights from the
    log-normal density, total stiffness ``k_sum``.
    """
    require(k_sum >= 0, "k_sum", "must be >= 0 N/m")
    require(r_med > 0, "r_med", "must be > 0 m")
    require(sigma > 0, "sigma", "must be > 0")
    z = np.linspace(-3.0, 3.0, int(n))
    w = np.exp(-0.5 * z ** 2)
    return k_sum * w / w.sum(), r_med * np.exp(sigma * z)


class PreisachModel:
    """Parallel Jenkins ensemble (see module docstring).

    Parameters
    ----------
    k0 : float
        Parallel elastic spring (N/m), >= 0.
    k_j : array_like
        Element stiffnesses (N/m), > 0.
    r_j : array_like
        Element slip displacements (m), > 0; thresholds are ``f_j = k_j r_j`` (N).
    """

    def __init__(self, k0: float, k_j, r_j):
        k_j = np.atleast_1d(np.asarray(k_j, float))
        r_j = np.atleast_1d(np.asarray(r_j, float))
        require(np.isfinite(k0) and k0 >= 0, "k0", "must be >= 0 N/m")
        require(k_j.shape == r_j.shape and k_j.size > 0, "k_j", "needs one r_j per element")
        keep = k_j > 0                    # elements of zero weight (e.g. from NNLS) do nothing
        require(np.all(k_j >= 0) and np.all(np.isfinite(k_j)), "k_j", "must be >= 0 N/m")
        require(np.all(r_j > 0) and np.all(np.isfinite(r_j)), "r_j", "must be > 0 m")
        if not keep.any():
            keep[:] = True
        self.k0, self.k_j, self.r_j = float(k0), k_j[keep].copy(), r_j[keep].copy()
        self.k_j = np.maximum(self.k_j, 1e-300)
        self._kind = {"kind": "discrete"}
        self.reset()

    @property
    def f_j(self) -> np.ndarray:
        """Slider thresholds (N)."""
        return self.k_j * self.r_j

    @property
    def params(self) -> dict:
        """Parameters: ``k0`` (N/m) and either the log-normal set or the element arrays."""
        if self._kind["kind"] == "lognormal":
            return {"k0": self.k0, **{k: v for k, v in self._kind.items() if k != "kind"}}
        return {"k0": self.k0, "k_j": self.k_j.tolist(), "r_j": self.r_j.tolist()}

    @classmethod
    def from_params(cls, params: dict) -> "PreisachModel":
        """From ``{k0, k_j, r_j}`` or the log-normal form ``{k0, k_sum, r_med, sigma[, n]}``."""
        p = dict(params)
        if "k_sum" in p:
            n = int(p.get("n", 32))
            kj, rj = lognormal_elements(p["k_sum"], p["r_med"], p["sigma"], n)
            m = cls(p["k0"], kj, rj)
            m._kind = {"kind": "lognormal", "k_sum": float(p["k_sum"]),
                       "r_med": float(p["r_med"]), "sigma": float(p["sigma"]), "n": n}
            return m
        return cls(p["k0"], p["k_j"], p["r_j"])

    @classmethod
    def from_virgin_curve(cls, depth, force, n_r: int = 40, r_max: float | None = None):
        """Invert a virgin loading curve into an ensemble (Iwan): NNLS on a grid of ``r_j``.

        Parameters
        ----------
        depth, force : array_like
            Monotone virgin loading curve, I (m) from 0 up and F_ind (N).
        n_r : int
            Number of candidate slip displacements, log-spaced up to ``r_max``.
        """
        I = np.asarray(depth, float)
        F = np.asarray(force, float)
        sel = I > 0
        I, F = I[sel], F[sel]
        r_max = float(r_max or I.max())
        r = np.geomspace(r_max / 200.0, r_max, int(n_r))
        A = np.column_stack([I] + [np.minimum(I, rj) for rj in r])
        x, _ = nnls(A, F)
        return cls(x[0], x[1:], r)

    def reset(self) -> None:
        """Erase: all sliders relaxed, surface at rest at zero depth."""
        self.g = np.zeros(self.k_j.size)
        self.state = np.zeros(3)          # u (m), previous I (m), previous F (N)

    def force(self, depth_path, reset: bool = True) -> np.ndarray:
        """F_ind (N) along an indenter depth history (m)."""
        path = np.ascontiguousarray(np.asarray(depth_path, float).ravel())
        require(path.size > 0 and np.all(np.isfinite(path)), "depth_path", "must be finite")
        if reset:
            self.reset()
        return _run_pi(path, self.state, self.g, self.k0, self.k_j, self.f_j)

    def surface_depth(self) -> float:
        """Current surface depth under the indenter (m)."""
        return float(self.state[0])

    def virgin_force(self, depth) -> np.ndarray:
        """Virgin loading curve F_v(I) (N) in closed form."""
        I = np.asarray(depth, float)[..., None]
        return self.k0 * I[..., 0] + np.sum(self.k_j * np.minimum(I, self.r_j), axis=-1)
