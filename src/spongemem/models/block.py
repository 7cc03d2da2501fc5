"""The paper's single-block friction model (section 3, eqs. 1-2), exactly.

A rigid block of the collapsed rod packing sits on a linear spring ``k`` (N/m) that pulls it
back to its rest position and is held by Coulomb friction of threshold ``f_s = mu * f_plate``
(N), with ``f_plate`` the normal force that the compressing plates put on the frictional
contacts.  Spring and slider act in *parallel* on the block (the paper's ``f_int = k x`` and
``f_fric = mu f_plate`` both act on the same mass element), and stick is rigid.

Sign conventions (``shared/CONVENTIONS.md``): ``u`` is the block's depth below its rest
position (m, > 0 into the sample), ``I`` the indenter depth (m), ``F_ind`` the force of the
block on the indenter (N, > 0 when the block pushes the indenter up).  The indenter touches the
block by contact only: it can push (``I > u`` would penetrate, so the block is dragged along),
never pull.  With friction ``q`` on the block (|q| <= f_s, > 0 upward) equilibrium reads
``F_ind = k u + q``.

Paper's eqs. in these variables: loading pushes the block to ``x_c = I_c`` with
``F_ind = k x_c + f_s`` (eq. 1: ``x_c = (f_ind - mu f_plate)/k``); after removal of the
indenter the block stays at ``x_d = x_c`` if ``k x_c <= f_s``, else slides back to
``x_d = f_s / k`` (eq. 2).

Loop in closed form (virgin block, one cycle 0 -> I_c -> 0, delta = f_s/k):

* loading, ``0 < I <= I_c``:   ``F = k I + f_s`` (rigid stick: F jumps to f_s at I = 0+);
* withdrawal: if ``I_c <= delta`` contact is lost at once (F = 0, dent I_c); otherwise the
  block follows the indenter up, ``F = max(k I - f_s, 0)``, and stops at ``I = delta``;
* later cycles start from the dent ``u0 = min(max depth so far, delta)``: F = 0 until
  ``I > u0``, then the loading branch again (the block has no memory beyond u0).

Loop area ``2 f_s I_c - f_s^2/(2k)`` for ``I_c > delta`` (linear in I_c), ``k I_c^2/2 + f_s I_c``
below.  A hold step (I unchanged) keeps the force: with rigid stick the friction force is
whatever it was (the k_t -> infinity limit of an elastic stick).
"""
from __future__ import annotations

import numpy as np

from spongemem.errors import require


def f_plate(sigma_plate: float, area: float) -> float:
    """Plate normal force on the frictional contacts of one block, ``sigma_plate * area``.

    Parameters
    ----------
    sigma_plate : float
        Mean normal plate stress (Pa, > 0 in compression).
    area : float
        Contact area carried by the block (m^2), e.g. the indenter footprint.

    Returns
    -------
    float
        Normal force (N).
    """
    require(sigma_plate >= 0, "sigma_plate", "must be >= 0 (compression positive)")
    require(area > 0, "area", "must be > 0")
    return float(sigma_plate) * float(area)


def _as_path(depth_path) -> np.ndarray:
    path = np.asarray(depth_path, dtype=float).ravel()
    require(path.size > 0 and np.all(np.isfinite(path)), "depth_path", "must be finite, non-empty")
    return path


class BlockModel:
    """Single frictional block (paper eqs. 1-2) under a displacement-controlled indenter.

    Parameters
    ----------
    k : float
        Restoring spring constant (N/m), > 0.
    mu : float
        Friction coefficient between rods, >= 0.
    f_plate : float
        Normal force from the plates on the block's contacts (N), >= 0.

    Notes
    -----
    Only ``k`` and the product ``mu * f_plate`` enter F-I loops; ``mu`` and ``f_plate`` are not
    separately identifiable from indentation data (fix ``f_plate`` from sigma_plate).
    """

    def __init__(self, k: float, mu: float, f_plate: float):
        require(np.isfinite(k) and k > 0, "k", "must be > 0 N/m")
        require(np.isfinite(mu) and mu >= 0, "mu", "must be >= 0")
        require(np.isfinite(f_plate) and f_plate >= 0, "f_plate", "must be >= 0 N")
        self.k, self.mu, self.f_plate = float(k), float(mu), float(f_plate)
        self.reset()

    # ------------------------------------------------------------------ API
    @property
    def params(self) -> dict:
        """Parameters in SI: ``k`` (N/m), ``mu`` (-), ``f_plate`` (N)."""
        return {"k": self.k, "mu": self.mu, "f_plate": self.f_plate}

    @classmethod
    def from_params(cls, params: dict) -> "BlockModel":
        """Build from a ``params`` dict; ``mu_f`` (N) may replace ``mu`` and ``f_plate``."""
        p = dict(params)
        if "mu_f" in p:
            mu_f = p.pop("mu_f")
            f = p.pop("f_plate", 1.0) or 1.0
            p.pop("mu", None)
            return cls(k=p["k"], mu=mu_f / f, f_plate=f)
        return cls(k=p["k"], mu=p["mu"], f_plate=p["f_plate"])

    @property
    def f_s(self) -> float:
        """Friction threshold ``mu * f_plate`` (N)."""
        return self.mu * self.f_plate

    def reset(self) -> None:
        """Erase the memory (gamma -> 0 and back): block at rest, no friction force."""
        self.u, self.q, self.I, self.F = 0.0, 0.0, 0.0, 0.0

    def surface_depth(self) -> float:
        """Current depth of the block (m): the residual dent once the indenter is out."""
        return self.u

    def force(self, depth_path, reset: bool = True) -> np.ndarray:
        """F_ind (N) along an indenter depth history, by incremental return mapping.

        Parameters
        ----------
        depth_path : array_like
            Indenter depths I (m, > 0 into the sample), one per sample in time order.
        reset : bool
            Start from the virgin state (default) or continue from the current state.
        """
        path = _as_path(depth_path)
        if reset:
            self.reset()
        out = np.empty(path.size)
        for n, I in enumerate(path):
            out[n] = self._step(float(I))
        return out

    # ------------------------------------------------------------- stepping
    def _step(self, I: float) -> float:
        """One return-mapping step to indenter depth ``I``; returns F_ind (N)."""
        k, fs = self.k, self.f_s
        if I == self.I:                       # hold: rate-independent, nothing changes
            return self.F
        if I > self.u:                        # would penetrate: block dragged down, slips
            self.u, self.q = I, fs            # friction resists downward motion
            self.F = k * I + fs
        else:
            # indenter at/above the surface: elastic predictor = block stuck, free of the
            # indenter (F = 0), friction must carry the whole spring force k u
            q_trial = -k * self.u
            if abs(q_trial) <= fs:            # stick: the dent is stored
                self.q, self.F = q_trial, 0.0
            else:                             # return map: slide up with q = -f_s ...
                u_free = fs / k               # ... until k u = f_s, unless the indenter is lower
                if I >= u_free:
                    self.u, self.q = I, -fs
                    self.F = k * I - fs
                else:
                    self.u, self.q, self.F = u_free, -fs, 0.0
        self.I = I
        return self.F

    # ---------------------------------------------------------- closed form
    def force_closed_form(self, depth_path) -> np.ndarray:
        """F_ind (N) from the closed-form branches (virgin start), for checking.

        The dent before each sample is ``u0 = max(I_prev, min(M, f_s/k))`` with ``M`` the
        deepest indentation so far; loading (``I > u0``) is on ``k I + f_s``; withdrawal is on
        ``max(k I - f_s, 0)`` while ``k M > f_s``, else 0; holds keep the force.
        """
        path = _as_path(depth_path)
        k, fs = self.k, self.f_s
        delta = fs / k
        prev = np.concatenate([[0.0], path[:-1]])
        M_prev = np.maximum.accumulate(np.concatenate([[0.0], path]))[:-1]
        u_prev = np.maximum(prev, np.minimum(M_prev, delta))
        u_prev[0] = 0.0
        F = np.where(path > u_prev, k * path + fs, 0.0)
        up = (path < prev) & (path <= u_prev) & (k * u_prev > fs)
        F = np.where(up, np.maximum(k * path - fs, 0.0), F)
        # holds repeat the previous force
        for n in np.nonzero(path == prev)[0]:
            F[n] = F[n - 1] if n > 0 else 0.0
        return F

    def x_c(self, f_ind: float) -> float:
        """Eq. 1: block depth (m) under an indenting force ``f_ind`` (N) on the loading branch."""
        return max(f_ind - self.f_s, 0.0) / self.k

    def x_d(self, x_c: float) -> float:
        """Eq. 2: residual block depth (m) after the indenter is removed from depth ``x_c``."""
        return x_c if self.k * abs(x_c) <= self.f_s else self.f_s / self.k

    def loop_area(self, I_c: float) -> float:
        """Closed-form dissipated energy (J) of the first cycle 0 -> I_c -> 0."""
        k, fs = self.k, self.f_s
        if k * I_c <= fs:
            return 0.5 * k * I_c ** 2 + fs * I_c
        return 2 * fs * I_c - fs ** 2 / (2 * k)
