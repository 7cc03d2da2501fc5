"""Frictional block chain under a flat punch: localized dents, growing memory, minor loops.

Model
-----
``N`` blocks at spacing ``a`` (m) along the sample surface, depth ``u_i`` (m, > 0 down).
Neighbours are coupled by shear springs ``k_c`` (N/m; free ends).  Each block is held to the
ground by

* an elastic spring ``k_e`` (N/m, optional, default 0) that engages at depth ``u_g`` (m,
  default 0): ``k_e max(u - u_g, 0)``, a densification stop (the collapsed cells under the
  block are closed and the packing stiffens, as the network's convex loading curves show), and
  in parallel
* a Jenkins element: a spring ``k`` (N/m) in series with a Coulomb slider of threshold
  ``tau_i = mu * p_i``.  The slider is the frictional rearrangement of the collapsed rods;
  its position is the stored (plastic) part of the dent, the spring its elastic part.

Confinement ``p_i = f_plate + beta * k * max(umax_i, 0)`` (N): the plate force on the block's
contacts plus a gain ``beta`` (-) on the deepest local compression reached, because compacting
the collapsed packing raises the local confining stress (it never drops while gamma is held;
an erase, ``reset()``, removes it).  ``beta = 0`` gives constant thresholds.  With
``f_plate -> 0`` the model is scale-free: I_d proportional to I_c and loop area to I_c^2.
Require ``mu * beta < 1`` (otherwise friction alone would hold any deformation).

A rigid flat punch covers the ``n_punch`` central blocks; contact only:
``u_i >= I`` on the punch, contact force ``P_i >= 0``, ``P_i (u_i - I) = 0``.
``F_ind = sum_i P_i`` (N, the blocks push the punch up).

Analytic decay length.  Where the Jenkins elements stick, each block has ground stiffness
``K = k + k_e`` and ``k_c (u_{i+1} - 2 u_i + u_{i-1}) = K u_i`` gives ``u_i ~ exp(-i a / D)``
with ``cosh(a / D) = 1 + K / (2 k_c)``, i.e. ``D = a / arccosh(1 + K / (2 k_c))``.  Where they
slide on a growing threshold (virgin loading, ``f_plate = 0``) the ground stiffness is
``k_e + mu beta k`` instead: ``D_slip = a / arccosh(1 + (k_e + mu beta k) / (2 k_c))``; friction
sets how localized the dent is.  Caveat: with ``mu beta < 1`` sliding softens the ground, so at
equal k, k_c the sliding dent is *longer* than the sticking one (defaults: 7.08 vs 5.01 mm); the
paper's more localized plastic dent then requires the collapsed state to have a larger
``k_e``/``k`` or a smaller ``k_c`` than the elastic state, which the model does not predict.

Algorithm (exact, incremental)
------------------------------
Each sample step I_{n-1} -> I_n is a monotone segment.  The coupling is ferromagnetic (an
M-matrix), so by the comparison principle every block moves monotonically in the punch's
direction during the segment; each block's ground force is then an explicit, continuous,
non-decreasing piecewise-linear function of its depth (elastic branch, slip on a constant
threshold, slip on a growing threshold).  The step is a piecewise-linear complementarity
problem, solved by a semismooth Newton / primal-dual active-set iteration: pick each block's
linear piece and the contact set from the current iterate, solve the tridiagonal system, repeat
until no block changes stick/slip piece or contact state and the true (not linearised)
residuals satisfy equilibrium and complementarity to round-off.  If that fails the segment is
split into equal substeps, which is exact for a rate-independent system on a monotone segment.
Holds (I unchanged) leave the state and the force unchanged.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from spongemem.errors import require


@njit(cache=True)
def _pieces(u, u0, g0, umax, s, k, mu, fp, beta, stops):
    """Linear piece ``G = c + d u`` of each block's ground force at iterate ``u``: the Jenkins
    element (code 0 stick, 1 slide, 2 slide on a growing threshold) plus the elastic spring
    stops ``k_j max(u - u_j, 0)`` (rows (k_j, u_j) of ``stops``; code + 3 * 2^j when engaged)."""
    n = u.size
    c = np.empty(n)
    d = np.empty(n)
    code = np.empty(n, np.int64)
    for i in range(n):
        el = g0[i] + k * (u[i] - u0[i])
        if s > 0:
            um = max(umax[i], 0.0)
            if u[i] > um:
                thr = mu * (fp + beta * k * u[i])
            else:
                thr = mu * (fp + beta * k * um)
            if el <= thr:
                c[i], d[i], code[i] = g0[i] - k * u0[i], k, 0
            elif u[i] <= um:
                c[i], d[i], code[i] = mu * (fp + beta * k * um), 0.0, 1
            else:
                c[i], d[i], code[i] = mu * fp, mu * beta * k, 2
        else:
            thr = -mu * (fp + beta * k * max(umax[i], 0.0))
            if el >= thr:
                c[i], d[i], code[i] = g0[i] - k * u0[i], k, 0
            else:
                c[i], d[i], code[i] = thr, 0.0, 1
        for j in range(stops.shape[0]):
            if stops[j, 0] > 0.0 and u[i] > stops[j, 1]:
                c[i] -= stops[j, 0] * stops[j, 1]
                d[i] += stops[j, 0]
                code[i] += 3 << j
    return c, d, code


@njit(cache=True)
def _residual(u, c, d, kc):
    """Net upward force each block needs from the punch: ground + coupling (N)."""
    n = u.size
    r = c + d * u
    for i in range(n):
        if i > 0:
            r[i] += kc * (u[i] - u[i - 1])
        if i < n - 1:
            r[i] += kc * (u[i] - u[i + 1])
    return r


@njit(cache=True)
def _solve(c, d, kc, fixed, I):
    """Tridiagonal solve: rows in ``fixed`` set u_i = I, others r_i = 0 (Thomas algorithm)."""
    n = c.size
    lo = np.zeros(n)
    di = np.zeros(n)
    up = np.zeros(n)
    rhs = np.zeros(n)
    for i in range(n):
        if fixed[i]:
            di[i] = 1.0
            rhs[i] = I
        else:
            di[i] = d[i]
            if i > 0:
                di[i] += kc
                lo[i] = -kc
            if i < n - 1:
                di[i] += kc
                up[i] = -kc
            rhs[i] = -c[i]
    for i in range(1, n):
        m = lo[i] / di[i - 1]
        di[i] -= m * up[i - 1]
        rhs[i] -= m * rhs[i - 1]
    x = np.empty(n)
    x[n - 1] = rhs[n - 1] / di[n - 1]
    for i in range(n - 2, -1, -1):
        x[i] = (rhs[i] - up[i] * x[i + 1]) / di[i]
    return x


@njit(cache=True)
def _step(u0, g0, umax, I, I_prev, punched, k, stops, kc, mu, fp, beta, maxit):
    """Solve one monotone segment to punch depth I; returns (ok, u, g, contact, r)."""
    n = u0.size
    s = 1.0 if I > I_prev else -1.0
    u = u0.copy()
    scale = max(abs(I), 1e-12)
    for i in range(n):
        scale = max(scale, abs(u0[i]))
        if s > 0 and punched[i] and u[i] < I:
            u[i] = I
    tol_u = 1e-12 * scale
    tol_f = tol_u * (k + np.sum(stops[:, 0]) + 2.0 * kc)
    contact = np.zeros(n, np.bool_)
    c, d, code = _pieces(u, u0, g0, umax, s, k, mu, fp, beta, stops)
    r = _residual(u, c, d, kc)
    for i in range(n):
        contact[i] = punched[i] and (u[i] <= I + tol_u) and r[i] >= 0.0
    for it in range(maxit):
        u = _solve(c, d, kc, contact, I)
        c2, d2, code2 = _pieces(u, u0, g0, umax, s, k, mu, fp, beta, stops)
        r = _residual(u, c2, d2, kc)
        ok = True
        same = True
        for i in range(n):
            if code2[i] != code[i]:
                same = False
            if contact[i]:
                if r[i] < -tol_f:
                    ok = False
            else:
                if abs(r[i]) > tol_f or (punched[i] and u[i] < I - tol_u):
                    ok = False
        if ok:
            for i in range(n):
                if contact[i]:
                    u[i] = I
            g = np.empty(n)
            for i in range(n):
                g[i] = c2[i] + d2[i] * u[i]
                for j in range(stops.shape[0]):                   # Jenkins part only
                    g[i] -= stops[j, 0] * max(u[i] - stops[j, 1], 0.0)
            return True, u, g, contact, r
        # new pieces and contact set from the iterate (primal-dual active set)
        c, d, code = c2, d2, code2
        for i in range(n):
            if punched[i]:
                diag = d[i] + 2.0 * kc
                contact[i] = (I - u[i] + r[i] / diag) > tol_u if not contact[i] else r[i] >= -tol_f
        if same and it > 3 * n:
            break
    return False, u, g0, contact, r


@njit(cache=True)
def _run(path, u, g, umax, I_prev, F_prev, punched, k, stops, kc, mu, fp, beta, maxit):
    """Drive the chain along ``path``; arrays u, g, umax are updated in place; returns F (N)."""
    F = np.empty(path.size)
    for nn in range(path.size):
        I = path[nn]
        if I == I_prev:
            F[nn] = F_prev
            continue
        nsub = 1
        while True:
            uu, gg, um, Ip = u.copy(), g.copy(), umax.copy(), I_prev
            good = True
            Fs = 0.0
            for j in range(1, nsub + 1):
                It = I_prev + (I - I_prev) * j / nsub
                ok, u1, g1, con, r = _step(uu, gg, um, It, Ip, punched, k, stops, kc, mu, fp, beta,
                                           maxit)
                if not ok:
                    good = False
                    break
                uu, gg, Ip = u1, g1, It
                for i in range(u.size):
                    um[i] = max(um[i], uu[i])
                Fs = 0.0
                for i in range(u.size):
                    if con[i]:
                        Fs += r[i]
            if good:
                break
            nsub *= 2
            if nsub > 4096:
                raise RuntimeError("chain step did not converge")
        u[:] = uu
        g[:] = gg
        umax[:] = um
        I_prev = I
        F_prev = max(Fs, 0.0)
        F[nn] = F_prev
    return F


class ChainModel:
    """Chain of frictional blocks indented by a rigid flat punch (see module docstring).

    Parameters
    ----------
    k : float
        Jenkins (stick) spring per block (N/m), > 0.
    k_c : float
        Shear coupling between neighbours (N/m), > 0.
    mu : float
        Friction coefficient (-), >= 0.
    f_plate : float
        Plate normal force on one block's contacts (N), >= 0.
    beta : float
        Confinement gain (-): extra normal force ``beta * k * umax`` per block; ``mu*beta < 1``.
    k_e : float
        Parallel purely elastic ground spring (N/m), >= 0.
    u_g : float
        Depth (m, >= 0) at which ``k_e`` engages: ``k_e max(u - u_g, 0)``.  0 (default) is a plain
        parallel spring; > 0 is a densification stop (the pores under the block are closed).
    k_e2, u_g2 : float
        A second stop ``k_e2 max(u - u_g2, 0)`` (N/m, m; default none): with the first, a
        two-knot piecewise-linear densification law (progressive compaction).
    n_blocks : int
        Number of blocks (odd, so the punch is centred).
    n_punch : int
        Blocks under the punch (odd, < n_blocks).
    a : float
        Block spacing (m).
    """

    def __init__(self, k=5.0, k_c=125.0, mu=0.5, f_plate=0.002, beta=1.0, k_e=0.0,
                 n_blocks=121, n_punch=5, a=1e-3, u_g=0.0, k_e2=0.0, u_g2=0.0):
        require(np.isfinite(k) and k > 0, "k", "must be > 0 N/m")
        require(np.isfinite(k_c) and k_c > 0, "k_c", "must be > 0 N/m")
        require(np.isfinite(mu) and mu >= 0, "mu", "must be >= 0")
        require(np.isfinite(f_plate) and f_plate >= 0, "f_plate", "must be >= 0 N")
        require(np.isfinite(beta) and beta >= 0 and mu * beta < 1, "beta",
                "must be >= 0 with mu*beta < 1")
        require(np.isfinite(k_e) and k_e >= 0, "k_e", "must be >= 0 N/m")
        require(np.isfinite(u_g) and u_g >= 0, "u_g", "must be >= 0 m")
        require(np.isfinite(k_e2) and k_e2 >= 0, "k_e2", "must be >= 0 N/m")
        require(np.isfinite(u_g2) and u_g2 >= 0, "u_g2", "must be >= 0 m")
        self.k_e2, self.u_g2 = float(k_e2), float(u_g2)
        self.stops = np.array([[float(k_e), float(u_g)], [self.k_e2, self.u_g2]])
        require(int(n_blocks) >= 3 and int(n_blocks) % 2 == 1, "n_blocks", "must be odd >= 3")
        require(1 <= int(n_punch) < int(n_blocks) and int(n_punch) % 2 == 1, "n_punch",
                "must be odd and < n_blocks")
        require(a > 0, "a", "must be > 0 m")
        self.k, self.k_c, self.mu, self.f_plate = float(k), float(k_c), float(mu), float(f_plate)
        self.beta, self.k_e, self.a, self.u_g = float(beta), float(k_e), float(a), float(u_g)
        self.n_blocks, self.n_punch = int(n_blocks), int(n_punch)
        c, h = self.n_blocks // 2, self.n_punch // 2
        self.punched = np.zeros(self.n_blocks, np.bool_)
        self.punched[c - h:c + h + 1] = True
        self.reset()

    @property
    def params(self) -> dict:
        """All parameters (SI): k, k_c, k_e (N/m), mu, beta (-), f_plate (N), a, u_g (m), sizes."""
        return {"k": self.k, "k_c": self.k_c, "mu": self.mu, "f_plate": self.f_plate,
                "beta": self.beta, "k_e": self.k_e, "u_g": self.u_g, "k_e2": self.k_e2,
                "u_g2": self.u_g2, "n_blocks": self.n_blocks,
                "n_punch": self.n_punch, "a": self.a}

    @classmethod
    def from_params(cls, params: dict) -> "ChainModel":
        """Build from a ``params`` dict; ``mu_f`` (N) and ``mu_beta`` (-) may replace mu*f, mu*beta."""
        p = dict(params)
        if "mu_f" in p or "mu_beta" in p:     # fitted combinations: put them on mu = 1
            mu = p.pop("mu", 1.0)
            p["f_plate"] = p.pop("mu_f", mu * p.get("f_plate", 0.0)) / mu
            p["beta"] = p.pop("mu_beta", mu * p.get("beta", 0.0)) / mu
            p["mu"] = mu
        return cls(**p)

    def reset(self) -> None:
        """Erase the memory: all blocks at rest, sliders relaxed, no compaction."""
        n = self.n_blocks
        self.u, self.g, self.umax = np.zeros(n), np.zeros(n), np.zeros(n)
        self.I, self.F = 0.0, 0.0

    def force(self, depth_path, reset: bool = True) -> np.ndarray:
        """F_ind (N) along an indenter depth history (m); see the module docstring."""
        path = np.ascontiguousarray(np.asarray(depth_path, dtype=float).ravel())
        require(path.size > 0 and np.all(np.isfinite(path)), "depth_path", "must be finite")
        if reset:
            self.reset()
        F = _run(path, self.u, self.g, self.umax, self.I, self.F, self.punched, self.k,
                 self.stops, self.k_c, self.mu, self.f_plate, self.beta, 40)
        self.I, self.F = float(path[-1]), float(F[-1])
        return F

    def surface_depth(self) -> float:
        """Depth of the surface under the punch (m), averaged over its footprint."""
        return float(self.u[self.punched].mean())

    def profile(self) -> tuple[np.ndarray, np.ndarray]:
        """Current surface profile: (x from the punch edge in m, depth below reference in m).

        ``x`` is ``(j + 1/2) a - w/2`` for block j counted from the centre, with punch width
        ``w = n_punch * a``; negative under the punch.
        """
        j = np.arange(self.n_blocks) - self.n_blocks // 2
        x = (np.abs(j) + 0.5) * self.a - 0.5 * self.n_punch * self.a
        return x, self.u.copy()

    def decay_length(self, sliding: bool = False) -> float:
        """Analytic decay length D (m): sticking (elastic) or sliding on a growing threshold.

        The tail of a dent is shallow, so a densification stop (``u_g > 0``) is not engaged there
        and ``k_e`` does not enter."""
        ke = (self.k_e if self.u_g == 0.0 else 0.0) + (self.k_e2 if self.u_g2 == 0.0 else 0.0)
        K = ke + (self.mu * self.beta * self.k if sliding else self.k)
        return self.a / float(np.arccosh(1.0 + K / (2.0 * self.k_c)))
