"""The :class:`Simulation`: one object that holds the state and runs dynamics or relaxation."""
from __future__ import annotations

from dataclasses import replace
import math

import numba
import numpy as np

from spongemem.errors import InputError, PassThroughError, require
from spongemem.engine import integrate as ig
from spongemem.engine import relaxation
from spongemem.engine.bodies import Contact, Floor, Indenter, Plate
from spongemem.engine.kernels import (BODY0, E_BEND, E_CN, E_CT, E_GRAV, E_STRETCH,
                                      GUARD_I, GUARD_J, MAX_OVL, MIN_DRATIO, N_CONT, N_SLIDE,
                                      N_STICK, compute_forces, reduce_stats)
from spongemem.engine.model import build_model, stable_dt
from spongemem.engine.neighbors import NB_GAP, NeighborList
from spongemem.engine.relaxation import RelaxResult
from spongemem.engine.viscous import euler_kv_block
from spongemem.network import Network

# a row that cleared contact by less than this many skins at the build counts as touching
BUSY_GAP = 0.1


class Simulation:
    """A 2D rod network between two plates, on a floor, under indenters.

    Parameters
    ----------
    network : Network
    contact : Contact
        Rod-rod contact law (friction, penalty stiffness, damping).
    floor : Floor or None
        The floor at y = 0 (default: a floor with mu = 0.5).
    plates : bool or (Plate, Plate)
        True puts plates touching the sample at x = 0 and x = L0 (mu = 0.5).
    indenters : sequence of Indenter
    gravity : float
        g in m/s^2, acting downward (default 9.81).
    mass_scale : float
        Explicit mass scaling (>= 1 makes the explicit step longer); gravity keeps the true mass.
    damping : float
        Numerical mass-proportional damping rate in 1/s (0: none), separate from Kelvin-Voigt.
    dt : float, optional
        Time step in s; default :func:`~spongemem.engine.model.stable_dt` with ``safety``.
    skin : float, optional
        Verlet skin of the contact list in m (default ``SKIN`` x the mean rod radius); the list
        is rebuilt when a node has moved half of it. Results do not depend on it beyond
        rounding (the order of some sums).
    threads : int, optional
        Number of threads (default: all of numba's, ``NUMBA_NUM_THREADS``); networks of fewer
        than ``NODES_PER_CHUNK`` nodes per thread use fewer. Results are reproducible for a
        given thread count.
    viscosity : {"auto", "explicit", "implicit"}
        How Kelvin-Voigt dashpots are integrated: ``explicit`` inside the force pass (the step
        shrinks to about 1 / (omega^2 tau)), ``implicit`` element by element after each step at
        the elastic step (:mod:`spongemem.engine.viscous`). ``auto`` (default) takes implicit
        when the explicit step would be less than half the elastic one.

    Examples
    --------
    >>> from spongemem import honeycomb
    >>> sim = Simulation(honeycomb(3, 2, l=1e-3, r=1e-4, segments=2), gravity=0.0)
    >>> sim.run(10)
    >>> sim.time > 0
    True
    """

    # smallest share of a thread, nodes: at gamma = 0.6 two chunks step a 4 k-node honeycomb
    # 1.76x faster than one (91 against 160 us), a 1.6 k-node one 1.13x; the demo's 537-node
    # network as fast (40-43 against 42-43 us compressed to 0.55, 22 against 17.5 us
    # unloaded), and in one chunk its results do not depend on the machine's thread count
    NODES_PER_CHUNK = 600
    # extra cost of a node whose Verlet row touches, in nodes' (see touched_ranges)
    ROW_WEIGHT = 12.0
    # default Verlet skin, in mean rod radii: on the demo's thick struts (r/l = 0.16) one
    # radius put 6.9 segments in a node's row, half a radius 4.2, and its step compressed to
    # 0.6 fell from 87 to 66 us; the list then rebuilds about twice as often (1 ms a build)
    SKIN = 0.5

    def __init__(self, network: Network, *, contact: Contact | None = None,
                 floor: Floor | None | bool = True, plates=True, indenters=(),
                 gravity: float = 9.81, mass_scale: float = 1.0, damping: float = 0.0,
                 dt: float | None = None, safety: float = 0.5, skin: float | None = None,
                 threads: int | None = None, viscosity: str = "auto"):
        require(math.isfinite(gravity) and gravity >= 0, "gravity", f"must be >= 0 m/s^2, got {gravity}")
        require(math.isfinite(mass_scale) and mass_scale >= 1.0, "mass_scale", f"must be >= 1, got {mass_scale}")
        require(math.isfinite(damping) and damping >= 0, "damping", f"must be >= 0 1/s, got {damping}")
        require(0 < safety <= 1, "safety", f"must be in (0, 1], got {safety}")
        require(viscosity in ("auto", "explicit", "implicit"), "viscosity",
                f"must be 'auto', 'explicit' or 'implicit', got {viscosity!r}")
        self.network = network
        self.contact = contact or Contact()
        self.model = md = build_model(network)
        N = md.n_nodes
        self.x = network.nodes.astype(float).copy()
        self.xp = self.x.copy()
        self.v = np.zeros((N, 2))
        self.f = np.zeros((N, 2))
        self.mass_scale = float(mass_scale)
        self.m = md.mass * mass_scale
        self.gvec = np.array([0.0, -gravity])
        self.damping = float(damping)
        self.fext = np.zeros((N, 2))   # applied nodal forces, N
        self.free = np.ones((N, 2), bool)
        self.vpres = np.zeros((N, 2))
        self.time = 0.0
        self.steps = 0
        self.force_evaluations = 0
        self.precon_factorisations = 0
        self.precon_stalls = 0      # preconditioned relaxations that handed over to FIRE
        self.precon_restarts = 0    # ... of them from the state they began in
        self.fire_given_up = 0      # FIRE runs after a stall given up as chattering
        b = network.thickness
        c = self.contact
        self.cp = np.array([c.stiffness * b, c.tangential, c.damping, c.mu, c.mu_k, c.guard,
                            c.rest_fraction])
        dt_el = stable_dt(md, self.m, c.stiffness * b, c.damping, safety, viscous=False)
        dt_kv = stable_dt(md, self.m, c.stiffness * b, c.damping, safety)
        has_kv = bool(np.any(md.seg_c > 0) or np.any(md.h_c > 0))
        self.viscosity = ("explicit" if not has_kv else
                          ("implicit" if dt_kv < 0.5 * dt_el else "explicit")
                          if viscosity == "auto" else viscosity)
        self.dt = float(dt) if dt is not None else (dt_el if self.viscosity == "implicit"
                                                     else dt_kv)
        require(self.dt > 0, "dt", f"must be > 0 s, got {self.dt}")
        # FIRE relaxes without Kelvin-Voigt viscosity, so its step is the elastic one
        self.dt_static = min(dt_el, 10 * self.dt) if dt is None else self.dt
        # all of numba's threads, not its current setting: each simulation sets that, and a
        # default one would take its chunking, hence its rounding, from the one before
        self.threads = int(threads or numba.config.NUMBA_NUM_THREADS)
        require(1 <= self.threads <= numba.config.NUMBA_NUM_THREADS, "threads",
                f"must be in [1, {numba.config.NUMBA_NUM_THREADS}], got {self.threads}")
        # bodies
        self.floor = Floor() if floor is True else (floor or None)
        if plates is True:
            plates = (Plate(0.0, "left"), Plate(network.width, "right"))
        self.plates = tuple(plates) if plates else ()
        self.indenters = list(indenters)
        for ind in self.indenters:
            self._check_indenter(ind)
        names = [ind.name for ind in self.indenters]
        require(len(set(names)) == len(names), "indenters", "names must be unique")
        self._planes = ([self.floor] if self.floor else []) + list(self.plates)
        P, K, S = len(self._planes), len(self.indenters), md.seg.shape[0]
        self.hist_pl = np.zeros((N, P))
        self.hst_pl = np.zeros((N, P), np.int8)
        self.hist_in = np.zeros((S, K, 2))
        self.hst_in = np.zeros((S, K, 2), np.int8)
        self.hist_inn = np.zeros((N, K))
        self.hst_inn = np.zeros((N, K), np.int8)
        self._packed = {}
        self._static = False
        self.acc = np.zeros(3)    # friction dissipation, viscous dissipation, work of bodies (J)
        self.kv_stats = np.zeros(2)   # implicit viscosity: CG iterations, unconverged solves
        # work chunks (one per thread); small networks run serially, where a parallel pass
        # would cost more in thread start-up than it saves
        self.chunks = max(1, min(self.threads, N // self.NODES_PER_CHUNK))
        self.fbuf = np.zeros((self.chunks, N, 2))
        # one chunk writes the force array itself, over every node and row; of several,
        # touched_ranges sets the ranges
        self.frange = np.array([[0, N, 0, N]] * self.chunks, np.int64)
        self._frange_builds = -1
        if self.chunks > 1:
            self._frange_static = _element_ranges(md, self.chunks)
            self._node_reach = _rod_reach(md)
        self.stats_raw = np.zeros((self.chunks, BODY0 + 2 * (P + K)))
        r_mean = float(md.seg_r.mean())
        self.skin = float(skin) if skin is not None else self.SKIN * r_mean
        require(self.skin > 0, "skin", f"must be > 0 m, got {self.skin}")
        # pairs closer than contact + mass_skin weigh in the relaxation masses
        self.mass_skin = 0.2 * r_mean
        self.neighbors = NeighborList(md.seg, md.seg_r, md.seg_rod, md.owner,
                                      np.ascontiguousarray(network.nodes, float),
                                      self.skin, md.seg_E, md.seg_m, self.cp)
        self.neighbors.build(self.x)
        self._check_rest_overlaps()
        self._evaluate(0.0)

    # ------------------------------------------------------------------ bodies
    def _pack(self):
        pl = np.zeros((len(self._planes), 8))
        for p, body in enumerate(self._planes):
            last = self._packed.get(id(body), body.position)
            du = body.position - last
            pl[p] = [*body.position, *body.normal, *du, *body.velocity]
        ind = np.zeros((len(self.indenters), 9))
        for k, body in enumerate(self.indenters):
            last = self._packed.get(id(body), body.position)
            ind[k] = body.row()
            ind[k, 5:7] = body.position - last
        mu_pl = np.array([[b.mu, b.mu_k] for b in self._planes]).reshape(-1, 2)
        mu_in = np.array([[b.mu, b.mu_k] for b in self.indenters]).reshape(-1, 2)
        return pl, mu_pl, ind, mu_in

    def _unpack(self, pl, ind):
        for p, body in enumerate(self._planes):
            body.position = pl[p, 0:2].copy()
            self._packed[id(body)] = body.position.copy()
        for k, body in enumerate(self.indenters):
            if body.shape == "round":
                body.position = np.array([ind[k, 1], ind[k, 2] - ind[k, 3]])
            else:
                body.position = ind[k, 1:3].copy()
            self._packed[id(body)] = body.position.copy()
        st = self.stats
        P = len(self._planes)
        for p, body in enumerate(self._planes):
            body.force = st[BODY0 + 2 * p: BODY0 + 2 * p + 2].copy()
        for k, body in enumerate(self.indenters):
            q = BODY0 + 2 * (P + k)
            body.force = st[q:q + 2].copy()

    def touched_ranges(self) -> np.ndarray:
        """(C, 4) node ranges per chunk of the element pass, updated after each list build
        (one chunk: every node): the nodes it writes (columns 0, 1: its elements', its
        contact nodes' and their rod neighbours', and those of the segments in their Verlet
        rows) and the nodes whose contacts it takes (2, 3). These split the nodes so that each chunk's cost is about
        equal: a node weighs 1, and ROW_WEIGHT more if its row touches or nearly does (holds
        tangential history, or cleared contact by less than BUSY_GAP skins at the build):
        such a row costs about that much more than one the kernels skip (measured on the
        16 k-node benchmark). Segments and hinges split by count."""
        nl = self.neighbors
        C, N = self.chunks, self.model.n_nodes
        if C > 1 and self._frange_builds != nl.builds:
            fr = self.frange
            fr[:, :2] = self._frange_static
            busy = nl.row[:, NB_GAP] < BUSY_GAP * self.skin
            w = np.cumsum(1.0 + self.ROW_WEIGHT * busy)
            cut = np.searchsorted(w, w[-1] * np.arange(1, C) / C)
            fr[:, 2] = np.concatenate([[0], cut])
            fr[:, 3] = np.concatenate([cut, [N]])
            for c in range(C):
                lo, hi = fr[c, 2], fr[c, 3]
                fr[c, 0] = min(fr[c, 0], lo)
                fr[c, 1] = max(fr[c, 1], hi)
                nbl = self._node_reach[0][lo:hi]
                if len(nbl):
                    fr[c, 0] = min(fr[c, 0], nbl.min())
                    fr[c, 1] = max(fr[c, 1], self._node_reach[1][lo:hi].max() + 1)
                e0, e1 = nl.ptr[lo], nl.ptr[hi]
                if e1 > e0:
                    sn = self.model.seg[nl.j[e0:e1]]
                    fr[c, 0] = min(fr[c, 0], sn.min())
                    fr[c, 1] = max(fr[c, 1], sn.max() + 1)
            self._frange_builds = nl.builds
        return self.frange

    def _args(self, pl, mu_pl, ind, mu_in):
        md, nl = self.model, self.neighbors
        # a relaxation seeks the static equilibrium, which Kelvin-Voigt viscosity does not
        # change: it runs without it (with tau >> dt it would make FIRE crawl)
        seg_c, h_c = (np.zeros_like(md.seg_c), np.zeros_like(md.h_c)) \
            if self._static or self.viscosity == "implicit" else (md.seg_c, md.h_c)
        return (self.fbuf, self.touched_ranges(), self.stats_raw, self.m, md.mass, self.gvec, self.fext, md.node_r, md.node_E,
                self.damping, md.seg, md.seg_l0, md.seg_k, seg_c, md.seg_r, md.seg_E, md.seg_m,
                md.seg_next, md.seg_rod, md.deg, md.owner,
                md.hinge, md.h_th0, md.h_k, h_c, nl.ptr, nl.j, nl.p, nl.row,
                nl.x0, nl.xi, nl.st, self.cp, pl, mu_pl, self.hist_pl, self.hst_pl, ind, mu_in,
                self.hist_in, self.hst_in, self.hist_inn, self.hst_inn)

    def _evaluate(self, dt):
        pl, mu_pl, ind, mu_in = self._pack()
        numba.set_num_threads(self.threads)
        compute_forces(self.x, self.xp, self.v, dt, self.f, *self._args(pl, mu_pl, ind, mu_in))
        self.force_evaluations += 1
        self.xp[:] = self.x
        self.stats = reduce_stats(self.stats_raw)
        self._unpack(pl, ind)

    def _check_rest_overlaps(self):
        pairs, _, _ = self.neighbors.pairs_in_contact()
        if len(pairs):
            raise InputError("segments", f"{len(pairs)} segment pairs overlap in the pristine "
                             "network; use fewer segments per rod or thinner rods")

    # ------------------------------------------------------------------ running
    def _loop(self, block, n, *extra):
        """Run a numba block function until it finishes, rebuilding the neighbour list."""
        numba.set_num_threads(self.threads)
        done_total = 0
        code = ig.DONE
        while True:
            pl, mu_pl, ind, mu_in = self._pack()
            done, code = block(n - done_total, *extra, self.x, self.xp, self.v, self.f,
                               self.free, *self._args(pl, mu_pl, ind, mu_in))
            done_total += done
            self.force_evaluations += done
            self.stats = reduce_stats(self.stats_raw)
            self._unpack(pl, ind)
            yield done
            if code == ig.GUARD:
                self._guard_error()
            if code == ig.REBUILD:
                self.neighbors.build(self.x)
                continue
            self.last_code = code
            return

    def run(self, steps: int) -> None:
        """Advance ``steps`` explicit time steps; bodies move with their ``velocity`` (m/s)."""
        require(isinstance(steps, (int, np.integer)) and steps >= 0, "steps",
                f"must be an integer >= 0, got {steps}")
        for done in self._loop(self._verlet, int(steps)):
            self.time += done * self.dt
            self.steps += done

    def _verlet(self, n, x, xp, v, f, free, *args):
        if self.viscosity == "implicit":
            return euler_kv_block(n, self.dt, self.model.seg_c, self.model.h_c, self.kv_stats,
                                  x, xp, v, f,
                                   free, self.vpres, self.neighbors.x_build, 0.5 * self.skin,
                                   self.acc, *args)
        return ig.verlet_block(n, self.dt, x, xp, v, f, free, self.vpres, 0.5 * self.skin,
                               self.acc, *args)

    def relax(self, rtol: float = 1e-4, *, ftol: float | None = None,
              max_iter: int = 200_000, method: str = "precon") -> RelaxResult:
        """Relax to mechanical equilibrium with FIRE; bodies hold still.

        Converged when the largest free nodal force is below ``ftol`` (N), by default ``rtol``
        times the load scale :attr:`force_scale`. ``method="precon"`` (default) runs FIRE on
        the force preconditioned by a sparse factorisation of the stiffness, with the forces
        taken at rest (4-60x fewer evaluations than the others; see
        :mod:`spongemem.engine.precon`); ``"fire"`` runs FIRE on the simulation's masses,
        with velocity-dependent forces; ``"dr"`` runs FIRE on dynamic-relaxation masses, each
        node at its own stable step, with the forces taken at rest (see
        :mod:`spongemem.engine.relax` for what the paths preserve; with friction or near
        buckling, where there are several stable states, methods and increment sizes can end
        on different ones). A preconditioned relaxation that stalls hands over to FIRE for the
        rest of ``max_iter``; if that ends more than ``precon.RESTART`` tolerances off
        equilibrium, FIRE starts again from the initial state with ``max_iter`` of its own.

        Examples
        --------
        >>> import spongemem as sm
        >>> from spongemem.engine import Contact, Simulation
        >>> sim = Simulation(sm.honeycomb(4, 3), contact=Contact(mu=0.5))
        >>> sim.set_gamma(0.05)
        >>> sim.relax().converged
        True
        """
        return relaxation.relax(self, rtol, ftol, max_iter, method)

    def _guard_error(self):
        i, j = int(self.stats[GUARD_I]), int(self.stats[GUARD_J])
        md = self.model
        first = np.searchsorted(md.seg_rod, md.seg_rod[[i, j]])
        raise PassThroughError(
            f"pass-through guard: segment {i - first[0]} of rod {md.seg_rod[i]} and segment "
            f"{j - first[1]} of rod {md.seg_rod[j]} (global segments {i}, {j}) came within "
            f"{self.contact.guard:.0%} of their contact distance at t = {self.time:.6g} s")

    def _check_indenter(self, ind: Indenter) -> None:
        lo, hi = (self.plates[0].x, self.plates[1].x) if self.plates else (0.0, self.network.width)
        require(lo <= ind.position[0] <= hi, f"{ind.name}.x",
                f"must lie over the sample, in [{lo:g}, {hi:g}] m, got {ind.position[0]:g}")
        require(ind.position[1] >= 0.0, f"{ind.name}.y", f"must be >= 0 m (above the floor), "
                f"got {ind.position[1]:g}")

    def add_indenter(self, indenter: Indenter) -> None:
        """Add an indenter to a running simulation (its contact history starts empty)."""
        self._check_indenter(indenter)
        require(indenter.name not in [i.name for i in self.indenters], "indenter.name",
                f"must be unique, {indenter.name!r} exists")
        self.indenters.append(indenter)
        S = self.model.seg.shape[0]
        N = self.model.n_nodes
        self.hist_in = np.concatenate([self.hist_in, np.zeros((S, 1, 2))], axis=1)
        self.hst_in = np.concatenate([self.hst_in, np.zeros((S, 1, 2), np.int8)], axis=1)
        self.hist_inn = np.concatenate([self.hist_inn, np.zeros((N, 1))], axis=1)
        self.hst_inn = np.concatenate([self.hst_inn, np.zeros((N, 1), np.int8)], axis=1)
        self.stats_raw = np.zeros((self.chunks, self.stats_raw.shape[1] + 2))
        self._evaluate(0.0)

    def set_friction(self, mu: float, mu_k: float | None = None, bodies: bool = True) -> None:
        """Set the friction coefficient of rod-rod contact and, with ``bodies``, of every body
        (floor, plates, indenters) from now on; sticking contacts keep their tangential
        springs, capped at the new mu F_n at the next step."""
        # every other field carried over (a field copied by hand was once forgotten)
        self.contact = replace(self.contact, mu=mu, mu_k=mu_k)
        self.cp[3], self.cp[4] = self.contact.mu, self.contact.mu_k
        for body in [*self._planes, *self.indenters] if bodies else []:
            body.mu, body.mu_k = self.contact.mu, self.contact.mu_k

    # ------------------------------------------------------------------ boundary helpers
    def clamp(self, end: int, ghost: int) -> None:
        """Clamp a rod end: hold ``end`` and its outside neighbour ``ghost`` (whose segment gives
        the clamp direction) in place. The bending spring at the clamp then covers only the half
        segment inside the rod, stiffness 2 EI / h, as the discrete elastica requires."""
        md = self.model
        self.fix([end, ghost])
        for q, (a, b, c) in enumerate(md.hinge):
            if b == end and ghost in (a, c):
                inner = c if a == ghost else a
                s = np.nonzero(((md.seg[:, 0] == end) & (md.seg[:, 1] == inner))
                               | ((md.seg[:, 1] == end) & (md.seg[:, 0] == inner)))[0][0]
                EI = md.seg_E[s] * math.pi * md.seg_r[s] ** 4 / 4
                tau = md.seg_c[s] / md.seg_k[s]
                md.h_k[q] = 2.0 * EI / md.seg_l0[s]
                md.h_c[q] = tau * md.h_k[q]
                return
        raise InputError("clamp", f"no hinge joins node {ghost} to node {end}")

    def fix(self, nodes, axes=(0, 1), velocity=(0.0, 0.0)) -> None:
        """Prescribe the motion of ``nodes`` along ``axes`` (velocity in m/s)."""
        nodes = np.atleast_1d(np.asarray(nodes, np.int64))
        for ax in axes:
            self.free[nodes, ax] = False
            self.vpres[nodes, ax] = velocity[ax]

    @property
    def gap(self) -> float:
        """Plate separation L in m."""
        require(len(self.plates) == 2, "plates", "this simulation has no plates")
        return self.plates[1].x - self.plates[0].x

    @property
    def gamma(self) -> float:
        """Global strain (L0 - L) / L0."""
        return (self.network.width - self.gap) / self.network.width

    def set_gamma(self, gamma: float, mode: str = "symmetric") -> None:
        """Place the plates at strain ``gamma`` (in [0, 1)): both move (``symmetric``) or only the
        right one (``one-sided``). The move is a jump; follow it with :meth:`relax`."""
        require(0.0 <= gamma < 1.0, "gamma", f"must be in [0, 1), got {gamma}")
        require(mode in ("symmetric", "one-sided"), "mode", f"must be 'symmetric' or 'one-sided', got {mode!r}")
        L0 = self.network.width
        left, right = self.plates
        if mode == "symmetric":
            left.position[0], right.position[0] = 0.5 * gamma * L0, L0 - 0.5 * gamma * L0
        else:
            left.position[0], right.position[0] = 0.0, L0 - gamma * L0

    # ------------------------------------------------------------------ read-out
    @property
    def force_scale(self) -> float:
        """Load scale EI/l^2 (N) of the mean rod, with l its mean length."""
        net = self.network
        EI = float(np.mean(net.rod_E * math.pi * net.rod_radius**4 / 4))
        return EI / float(np.mean(net.rod_lengths()))**2

    def energies(self) -> dict:
        """Energies of the layer in J: kinetic, stretch, bend, contact (normal, tangential),
        gravity, and the accumulated friction / viscous dissipation and work of the bodies."""
        st = self.stats
        # summed exactly (math.fsum): a compiled sum's order, and so its last bit, may depend
        # on whether the process compiled the kernel or loaded it from the cache
        kinetic = 0.5 * math.fsum(self.m * (self.v[:, 0] ** 2 + self.v[:, 1] ** 2))
        return {"kinetic": kinetic, "stretch": st[E_STRETCH],
                "bend": st[E_BEND], "contact_normal": st[E_CN], "contact_tangential": st[E_CT],
                "gravity": st[E_GRAV], "dissipated_friction": float(self.acc[0]),
                "dissipated_viscous": float(self.acc[1]), "work_bodies": float(self.acc[2])}

    def total_energy(self) -> float:
        """Kinetic + elastic + gravitational energy minus the work done by bodies, plus all
        dissipated energy (J): constant up to integration error."""
        e = self.energies()
        return (e["kinetic"] + e["stretch"] + e["bend"] + e["contact_normal"]
                + e["contact_tangential"] + e["gravity"] + e["dissipated_friction"]
                + e["dissipated_viscous"] - e["work_bodies"])

    def contact_summary(self) -> dict:
        """Rod-rod contact counts and the largest overlap (fraction of r) at the last step."""
        st = self.stats
        return {"contacts": int(st[N_CONT]), "sticking": int(st[N_STICK]),
                "sliding": int(st[N_SLIDE]), "max_overlap": float(st[MAX_OVL]),
                "min_distance_ratio": float(st[MIN_DRATIO])}

    def inertial_number(self, strain_rate: float) -> float:
        """Loading rate (1/s) times the bending period l^2 sqrt(rho_eff A / EI) of a mean rod:
        quasi-static loading needs this << 1, and mass scaling raises it."""
        net = self.network
        r = float(np.mean(net.rod_radius))
        A, I = math.pi * r * r, math.pi * r**4 / 4
        rho = float(np.mean(net.rod_rho)) * self.mass_scale
        l = float(np.mean(net.rod_lengths()))
        return abs(strain_rate) * l * l * math.sqrt(rho * A / (float(np.mean(net.rod_E)) * I))


def _element_ranges(md, C: int) -> np.ndarray:
    """(C, 2) node ranges lo..hi that chunk c's segments and hinges (contiguous ranges of
    each) write."""
    S, H = md.seg.shape[0], md.hinge.shape[0]
    out = np.zeros((C, 2), np.int64)
    for c in range(C):
        parts = [md.seg[(S * c) // C:(S * (c + 1)) // C].ravel(),
                 md.hinge[(H * c) // C:(H * (c + 1)) // C].ravel()]
        allp = np.concatenate([p for p in parts if p.size] or [np.zeros(1, np.int64)])
        out[c] = allp.min(), allp.max() + 1
    return out


def _rod_reach(md):
    """For each node, the smallest and largest node of the segments that hold it (its rod
    neighbours, which bound its normal cone in contact)."""
    N = md.n_nodes
    lo, hi = np.arange(N), np.arange(N)
    for a, b in ((0, 1), (1, 0)):
        np.minimum.at(lo, md.seg[:, a], md.seg[:, b])
        np.maximum.at(hi, md.seg[:, a], md.seg[:, b])
    return lo, hi
