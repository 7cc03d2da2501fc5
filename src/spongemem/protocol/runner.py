"""Run a config's steps on a :class:`~spongemem.engine.Simulation`, recording as it goes.

Bodies move in one of two ways (``solver.mode``):

- ``rate``: explicit dynamics, bodies at constant speed. The speed is set by the inertial
  number I_n (``solver.inertial_number``): plates and indenters move at I_n l / T_b, with
  T_b = l^2 sqrt(rho A / EI) the bending period of a rod. Mass-proportional
  numerical damping (default 1 / T_b) removes the ringing of snap-throughs. Every move ends
  with a FIRE relaxation (``solver.settle``, default on), so turning points and the states
  after each step are equilibria; turn it off to follow viscous relaxation in a ``hold``.
- ``quasistatic``: jumps of at most ``plate_increment`` (default r/2 per plate) or
  ``depth_increment`` (default l/4), each followed by a FIRE relaxation.

Depth zero (CONVENTIONS): at the first indentation after a compression, release or reset the
indenter's first-contact height with the relaxed, unindented surface is computed from the
rod geometry (:func:`~spongemem.analysis.surface.first_contact_height`); that surface is the
reference profile of every cycle until the next compression.
"""
from __future__ import annotations

from dataclasses import dataclass, field
import math
import time

import numpy as np

from spongemem.analysis.observables import (compression_observables, cycle_observables,
                                            dent_observables)
from spongemem.analysis.surface import (first_contact_height, floor_gap, footprint_half_width,
                                        surface_profile)
from spongemem.engine import Contact, Floor, Indenter, Plate, Simulation
from spongemem.errors import InputError
from spongemem.protocol import config as C
from spongemem.protocol.steps import (build_network, expand,  # noqa: F401 (re-exported)
                                      indenter_size)
from spongemem.results.rundir import ENERGIES, PACKING_BANDS, PHASES, RunWriter
from spongemem.results.snapshots import SnapshotWriter, segment_state, segment_tension


@dataclass
class _Cycle:
    index: int
    protocol: str
    names: tuple
    first: int
    depth: float = 0.0
    profile_max: np.ndarray = field(default=None)
    motion: str = "rate"
    start: dict = field(default_factory=dict)     # indenter name -> start height (m)


def run_writer(cfg: C.RunConfig, net, out) -> RunWriter:
    """The run directory writer of a network run: its profile bins are ``output.profile_bin``
    wide (default l/4) across the sample width."""
    binw = cfg.output.profile_bin or float(np.mean(net.rod_lengths())) / 4
    nb = max(4, int(round(net.width / binw)))
    return RunWriter(out, cfg.model_dump(mode="json"), [i.name for i in cfg.indenters],
                     (np.arange(nb) + 0.5) * net.width / nb)


class Runner:
    """Executes a :class:`~spongemem.protocol.config.RunConfig` and writes its run directory.

    Parameters
    ----------
    cfg : validated config.
    out : run directory.
    progress : optional callable(fraction, text) called after each operation.
    """

    def __init__(self, cfg: C.RunConfig, out, progress=None, span: tuple[int, int] | None = None):
        self.cfg = cfg
        self.net = build_network(cfg)
        self.l = float(np.mean(self.net.rod_lengths()))
        self.r = float(np.mean(self.net.rod_radius))
        self.mu = cfg.contact.mu
        self.mode, self.inertial = cfg.solver.mode, cfg.solver.inertial_number
        self.depth_increment = cfg.solver.depth_increment
        self.plate_increment = cfg.solver.plate_increment
        self.ops = expand(cfg)
        # the steps against the network before anything is written (an earlier run in
        # ``out`` stays as it was)
        self.T_b = bending_period(self.net)
        self._check_ops()
        # span: run only operations lo..hi-1, a branch that starts at a reset (see
        # spongemem.protocol.branches); the settings the earlier operations leave are replayed
        self.span = span or (0, len(self.ops))
        self.progress = progress or (lambda frac, text: None)
        self.writer = run_writer(cfg, self.net, out)
        self.bins = self.writer.bins
        self.snaps = SnapshotWriter(self.writer.dir / "snapshots") if cfg.output.snapshots else None
        self.relaxations, self.unconverged, self.worst_residual = 0, 0, 0.0
        self.extended = 0      # extra rounds given to relaxations stopped mid-rearrangement
        self.near_tolerance = 0    # capped relaxations within NEAR tolerances
        self.stalls = self.restarts = 0    # preconditioned relaxations stalled; restarted
        self.given_up = 0      # FIRE runs after a stall given up as chattering
        self.last_residual = math.nan   # of the relaxation since the last record, / tolerance
        # per config step: wall time (s), force evaluations, relaxations, capped relaxations
        self.costs: dict[int, list] = {}
        # (gamma at the start, first record, last record, quasi-static) of each compression
        self.loading_curves: list[tuple[float, int, int, bool]] = []
        self.compression_records: list[int] = []
        lo = self.span[0]
        self.first_cycle = sum(op.kind == "withdraw" for op in self.ops[:lo])
        for op in self.ops[:lo]:
            self._setting(op)
        self.sim = None
        if lo == 0:
            self._new_sim()
        elif self.ops[lo].kind != "reset":
            raise ValueError(f"a span must start at a reset, not at {self.ops[lo].kind}")

    # ------------------------------------------------------------------ set-up
    # the fastest punch a rate step may ask for: inertial number 0.3, the solver's own limit
    MAX_INERTIAL = 0.3

    def _check_ops(self):
        """The steps' positions and speeds against the network, before anything runs."""
        top = self.MAX_INERTIAL * self.l / self.T_b
        for op in self.ops:
            if op.rate is not None and op.rate > top:
                raise InputError(f"steps[{op.step}].rate", f"at most {top:.3g} m/s on this "
                                 f"network (inertial number {self.MAX_INERTIAL})")
            if op.x is not None and op.x > self.net.width:
                raise InputError(f"steps[{op.step}].x", f"must be in [0, {self.net.width:g}] m")

    def _new_sim(self):
        cfg, c = self.cfg, self.cfg.contact
        mu = self.mu
        contact = Contact(mu=mu, mu_k=c.mu_k if c.mu_k is not None and c.mu_k <= mu else None,
                          stiffness=c.stiffness, tangential=c.tangential, damping=c.damping,
                          rest_fraction=c.rest_fraction)
        pm = c.plate_mu if c.plate_mu is not None else mu
        fm = c.floor_mu if c.floor_mu is not None else mu
        damping = cfg.solver.damping if cfg.solver.damping is not None else 1.0 / self.T_b
        inds = []
        for i in cfg.indenters:
            size = indenter_size(i.shape, i.diameter, i.width, self.l)
            x = i.x if i.x is not None else 0.5 * self.net.width
            if x > self.net.width:
                raise InputError(f"indenters.{i.name}.x", f"must be in [0, {self.net.width:g}] m")
            kw = {"diameter": size} if i.shape == "round" else {"width": size}
            inds.append(Indenter(x, self._park_height(), shape=i.shape, mu=i.mu if i.mu is not None
                                 else mu, name=i.name, **kw))
        self.sim = Simulation(self.net, contact=contact, floor=Floor(mu=fm),
                              plates=(Plate(0.0, "left", mu=pm), Plate(self.net.width, "right", mu=pm)),
                              indenters=inds, gravity=cfg.solver.gravity, damping=damping,
                              threads=cfg.solver.threads, viscosity=cfg.solver.viscosity)
        self.zero: dict[str, float] = {}
        self.reference = None
        self.sites: list[tuple[float, float]] = []
        # per gamma: the reference surface for the erase check and the record it was taken at
        self.erase_ref: dict[float, tuple[np.ndarray, int]] = {}
        self._relax(self.cfg.solver.rtol)
        self.pristine = self.sim.x.copy()
        self.release_rms = math.nan

    # a relaxation that reaches solver.max_iter with a residual above AVALANCHE x the load
    # scale stopped inside a rearrangement (a node off balance by a rod's bending force), not
    # in the chatter of a jammed packing; it gets up to EXTENSIONS more rounds of max_iter,
    # as long as each round at least halves the residual (a chattering one does not)
    AVALANCHE, EXTENSIONS = 1.0, 3
    # a capped relaxation within this many tolerances is reported as near it
    NEAR = 10.0

    def _relax(self, rtol):
        """FIRE relaxation capped at ``solver.max_iter`` (extended while the packing is still
        rearranging, see ``AVALANCHE``); unconverged ones are counted (and reported) rather
        than stopping the run: deep in densification frictional packings can keep a residual
        far above the tolerance."""
        sol, sim = self.cfg.solver, self.sim
        stalls, restarts, given_up = sim.precon_stalls, sim.precon_restarts, sim.fire_given_up
        res = sim.relax(rtol, max_iter=sol.max_iter, method=sol.relax)
        before = math.inf
        for _ in range(self.EXTENSIONS):
            if res.converged or res.residual <= self.AVALANCHE * sim.force_scale \
                    or res.residual > 0.5 * before:
                break
            self.extended += 1
            before = res.residual
            res = sim.relax(rtol, max_iter=sol.max_iter, method=sol.relax)
        self.relaxations += 1
        self.last_residual = res.residual / res.tolerance
        self.stalls += sim.precon_stalls - stalls
        self.restarts += sim.precon_restarts - restarts
        self.given_up += sim.fire_given_up - given_up
        if not res.converged:
            self.unconverged += 1
            self.near_tolerance += res.residual <= self.NEAR * res.tolerance
            self.worst_residual = max(self.worst_residual, res.residual / sim.force_scale)
        return res

    def _park_height(self):
        # above any surface the sample can reach: it bulges up by at most ~ gamma L0 / 2
        return self.net.height + 0.5 * self.net.width + 4 * self.l

    # ------------------------------------------------------------------ read-out
    def profile(self):
        md = self.sim.model
        return surface_profile(self.sim.x, md.seg, md.seg_r, self.bins)

    def _indenter(self, name) -> Indenter:
        return next(i for i in self.sim.indenters if i.name == name)

    def _record(self, step, cycle, phase):
        s = self.sim
        e = s.energies()
        cs = s.contact_summary()
        pf = np.array([p.force for p in s.plates])
        sig = 0.5 * (s.plates[0].normal_force + s.plates[1].normal_force) / (
            self.net.thickness * self.net.height)
        depth = np.array([self.zero[i.name] - i.position[1] if i.name in self.zero else np.nan
                          for i in s.indenters])
        self.writer.record({
            "time": s.time, "gamma": s.gamma, "step": step, "cycle": cycle,
            "phase": PHASES.index(phase), "plate_force": pf, "sigma_plate": sig,
            "indenter_position": np.array([i.position for i in s.indenters]), "depth": depth,
            "indenter_force": np.array([i.force for i in s.indenters]),
            "energy": np.array([e[k] for k in ENERGIES]),
            "contacts": np.array([cs["contacts"], cs["sticking"], cs["sliding"]]),
            "max_overlap": cs["max_overlap"], "residual": self.last_residual,
            "profile": self.profile()})
        self.last_residual = math.nan
        return sig

    def _snapshot(self, label):
        if self.snaps is None:
            return
        s, md = self.sim, self.sim.model
        pairs, st, _ = s.neighbors.pairs_in_contact()
        self.snaps.write(label, s.time, s.x, md.seg, md.node_r,
                         segment_state(len(md.seg), pairs, st),
                         segment_tension(s.x, md.seg, md.seg_l0, md.seg_k), md.seg_rod)

    # ------------------------------------------------------------------ motion
    def _move(self, targets, op, cycle, phase, spacing):
        """Move bodies to their target positions, recording every ``spacing`` (m) of travel."""
        s, sol = self.sim, self.cfg.solver
        starts = [b.position.copy() for b, _ in targets]
        dist = max(float(np.linalg.norm(t - p)) for (_, t), p in zip(targets, starts))
        if dist == 0.0:
            return
        if self.mode == "quasistatic":
            inc = min(spacing, self.depth_increment or self.l / 4) if phase in ("load", "unload") \
                else (self.plate_increment or 0.5 * self.r)
            n = max(1, math.ceil(dist / inc))
        else:
            n = max(1, math.ceil(dist / spacing))
        for k in range(1, n + 1):
            goal = [p + (t - p) * k / n for (_, t), p in zip(targets, starts)]
            if self.mode == "quasistatic":
                for (b, _), g in zip(targets, goal):
                    b.position = g
                self._relax(sol.rtol)
            else:
                speed = op.rate if op.rate is not None else self._speed()
                chunk = max(float(np.linalg.norm(g - b.position)) for (b, _), g in zip(targets, goal))
                steps = max(1, math.ceil(chunk / (speed * s.dt)))
                for (b, _), g in zip(targets, goal):
                    b.velocity = (g - b.position) / (steps * s.dt)
                s.run(steps)
                for (b, _), g in zip(targets, goal):
                    b.velocity = np.zeros(2)
                    b.position = g.copy()
            if k < n:
                self._record(op.step, cycle, phase)
        if self.mode == "rate" and sol.settle:
            self._relax(sol.rtol)
        self._record(op.step, cycle, phase)

    def _speed(self):
        # plates and indenters move at the same speed I_n l / T_b: the material next to a
        # plate then moves as fast as the material under the punch (a faster plate loads the
        # sample through inertia and numerical drag, not through its rods)
        return self.inertial * self.l / self.T_b

    # ------------------------------------------------------------------ operations
    def _set_gamma_targets(self, gamma, mode):
        L0 = self.net.width
        left, right = self.sim.plates
        if mode == "symmetric":
            lx, rx = 0.5 * gamma * L0, L0 - 0.5 * gamma * L0
        else:
            lx, rx = 0.0, L0 - gamma * L0
        return [(left, np.array([lx, 0.0])), (right, np.array([rx, 0.0]))]

    def _park(self):
        """Lift every indenter well clear of the sample (they must not act as a lid while the
        plates move) and forget the depth zeros."""
        for ind in self.sim.indenters:
            ind.position = np.array([ind.position[0], max(ind.position[1], self._park_height())])
        self.zero, self.reference = {}, None

    def _compress(self, op, gamma, phase):
        self._park()
        g0 = self.sim.gamma
        first = self.writer.records
        self._move(self._set_gamma_targets(gamma, op.mode), op, -1, phase, 0.005 * self.net.width)
        if phase == "release":
            self._come_to_rest(op)
            # the erase test's first half: back on the floor, near the pristine network?
            self.release_rms = float(np.sqrt(np.mean(np.sum((self.sim.x - self.pristine) ** 2, 1))))
        if phase == "compress":
            self._packing(gamma)
            self.loading_curves.append((g0, first - 1 if first else 0, self.writer.records - 1,
                                        self.mode == "quasistatic"))
            key = round(gamma, 6)
            new = self.profile()
            if key in self.erase_ref and self.sites and g0 == 0.0:
                old, since = self.erase_ref[key]
                dents = [np.nanmean((old - new)[np.abs(self.bins - xc) <= hw]) for xc, hw in self.sites]
                both = np.isfinite(old) & np.isfinite(new)
                self.writer.erase({"gamma": gamma, "I_d_old_sites": float(np.nanmean(dents)),
                                   "rms": float(np.sqrt(np.mean((new - old)[both] ** 2))),
                                   "sites": len(self.sites), "node_rms": self.release_rms,
                                   "record": self.writer.records,
                                   "since": since})
                self.sites = []
            self.erase_ref.setdefault(key, (new, self.writer.records))

    def _packing(self, gamma):
        """Rod area fraction per height band (bands of H0/8) and the top surface after a
        compression: does the compacted zone reach the indented surface?"""
        md, x = self.sim.model, self.sim.x
        mid = 0.5 * (x[md.seg[:, 0], 1] + x[md.seg[:, 1], 1])
        area = 2.0 * md.seg_r * np.linalg.norm(x[md.seg[:, 1]] - x[md.seg[:, 0]], axis=1)
        dh = self.net.height / 8
        band = np.clip((mid / dh).astype(int), 0, PACKING_BANDS - 1)
        phi = np.bincount(band, weights=area, minlength=PACKING_BANDS)[:PACKING_BANDS]
        width = self.sim.plates[1].position[0] - self.sim.plates[0].position[0]
        self.writer.packing({"gamma": gamma, "phi": phi / (dh * width), "surface": self.profile(),
                             "bottom": float(np.min(x[:, 1] - md.node_r)),
                             "floor_gap": floor_gap(x, md.node_r, 2.0 * self.l),
                             "motion": self.mode})

    GRAVITY_BOOST = 100.0    # settling a released sample: x gravity for the numerical free fall

    def _come_to_rest(self, op):
        """After a release the sample must come back to rest on the floor, as a sponge does.
        A light elastic network takes seconds of simulated time to fall and tip back (its
        weight is ~1e-4 of the rod force scale), and the plates at L0 can hold a sample that
        is tilted or not yet back to its width by friction. So: open the plates by half a rod
        length on each side, let the sample down onto the floor (a rigid drop to contact,
        then relaxations under ``GRAVITY_BOOST`` x g, which shortcut the slow free fall and
        tipping; the sag at 100 g is ~1e-2 l per strut), relax under the true g, close the
        plates back to L0 (gamma = 0) and settle. Skipped without gravity."""
        s, md = self.sim, self.sim.model
        if self.cfg.solver.gravity <= 0:
            self._settle()
            return
        shut = self._set_gamma_targets(0.0, "symmetric")
        opened = [(b, t + np.array([(-1 if k == 0 else 1) * 0.5 * self.l, 0.0]))
                  for k, (b, t) in enumerate(shut)]
        self._move(opened, op, -1, "release", 0.005 * self.net.width)
        g0 = s.gvec.copy()
        try:
            s.gvec[:] = self.GRAVITY_BOOST * g0
            for _ in range(3):
                gap = float(np.min(s.x[:, 1] - md.node_r))
                if gap > 1e-3 * self.r:
                    s.x[:, 1] -= gap
                    s.xp[:] = s.x
                    s.neighbors.build(s.x)
                if self._relax(self.cfg.solver.rtol).converged and gap <= 1e-3 * self.r:
                    break
        finally:
            s.gvec[:] = g0
        self._relax(self.cfg.solver.rtol)
        self._move(shut, op, -1, "release", 0.005 * self.net.width)
        self._settle()

    def _settle(self):
        """Relax tightly (rtol / 10) before a surface is measured: at rtol the slow collective
        modes (gravity, the bulge) leave the surface ~1e-2 l short of equilibrium."""
        self._relax(0.1 * self.cfg.solver.rtol)

    def _ensure_zero(self, names, field=None):
        """Depth zeros of the indenters ``names`` (CONVENTIONS: first contact with the
        unindented surface at the current gamma): from the rods as they were when the
        reference profile was taken, so that an indenter zeroed after dents elsewhere (a
        moved one, a second one) still measures from the unindented sample. Each starts
        its clearance above the higher of that and the surface as it is now."""
        if self.reference is None:
            self._settle()
            self.reference = self.profile()
            self.reference_x = self.sim.x.copy()
        md = self.sim.model
        for n in names:
            if n in self.zero:
                continue
            ind = self._indenter(n)
            y0, now = (first_contact_height(x, md.seg, md.seg_r, ind.position[0], ind.shape,
                                            ind.size) for x in (self.reference_x, self.sim.x))
            if not math.isfinite(y0):
                raise InputError(field or f"indenters.{n}.x", "the indenter misses the sample")
            self.zero[n] = y0
            top = max(y0, now) if math.isfinite(now) else y0
            ind.position = np.array([ind.position[0], top + self._clearance(ind)])
        self._relax(self.cfg.solver.rtol)

    def _clearance(self, ind):
        return 0.25 * self.l

    def _indent(self, op, cycle_index):
        if op.x is not None:
            ind = self._indenter(op.names[0])
            if ind.position[0] != op.x:
                # lifted clear of the sample, moved, and zeroed again at the new site
                ind.position = np.array([op.x, max(ind.position[1], self._park_height())])
                self.zero.pop(ind.name, None)
        self._ensure_zero(op.names, f"steps[{op.step}].x" if op.x is not None else None)
        cyc = _Cycle(cycle_index, op.protocol, op.names, self.writer.records, op.value,
                     motion=self.mode,
                     start={n: float(self._indenter(n).position[1]) for n in op.names})
        targets = [(self._indenter(n), np.array([self._indenter(n).position[0],
                                                 self.zero[n] - op.value])) for n in op.names]
        self._move(targets, op, cycle_index, "load", self.l / self.cfg.output.samples_per_rod)
        cyc.profile_max = self.profile()
        self._snapshot(f"cycle{cycle_index}_max")
        return cyc

    def _withdraw(self, op, cyc):
        # back to the start height (CONVENTIONS), the clearance above the zero unless the
        # surface stood higher there when the cycle began
        targets = [(self._indenter(n), np.array([self._indenter(n).position[0], cyc.start[n]]))
                   for n in cyc.names]
        self._move(targets, op, cyc.index, "unload", self.l / self.cfg.output.samples_per_rod)
        self._settle()
        self._snapshot(f"cycle{cyc.index}_after")
        after = self.profile()
        ser = self.writer.series()
        last = self.writer.records
        depth = ser["depth"][cyc.first:last]
        force = ser["indenter_force"][cyc.first:last, :, 1]
        for n in cyc.names:
            k = [i.name for i in self.sim.indenters].index(n)
            ind = self._indenter(n)
            ob = cycle_observables(depth[:, k], force[:, k])
            hw = footprint_half_width(ind.shape, ind.size, ob["I_c"])
            dent = dent_observables(self.bins, self.reference, cyc.profile_max, after,
                                    float(ind.position[0]), hw, ob["I_c"])
            self.sites.append((float(ind.position[0]), hw))
            self.writer.cycle({
                "index": cyc.index, "protocol": cyc.protocol, "indenter": n,
                "gamma": self.sim.gamma, "mu": self.mu,
                "motion": cyc.motion if cyc.motion == self.mode else "mixed", **ob, **dent,
                "x": float(ind.position[0]), "half_width": hw,
                "first_record": cyc.first, "last_record": last - 1,
                "profile_max": cyc.profile_max, "profile_after": after,
                "reference": self.reference})

    def _hold(self, op):
        s = self.sim
        n = int(math.ceil(op.value / s.dt))
        if n > 50_000_000:
            raise InputError(f"steps[{op.step}].time", f"needs {n} explicit steps of {s.dt:.3g} s; "
                             "use a shorter hold")
        chunk = max(1, n // 50)
        done = 0
        while done < n:
            s.run(min(chunk, n - done))
            done += min(chunk, n - done)
            self._record(op.step, -1, "hold")

    def run(self):
        """Execute every operation; the run directory is complete (or, when interrupted, holds
        everything finished) when this returns or raises."""
        cycle, open_cycle = self.first_cycle, None
        lo, hi = self.span
        try:
            if lo == 0:
                self._record(-1, -1, "idle")
            for q in range(lo, hi):
                op = self.ops[q]
                cost = (time.perf_counter(), self.sim, self._evaluations(), self.relaxations,
                        self.unconverged)
                try:
                    open_cycle, cycle = self._execute(op, open_cycle, cycle)
                finally:
                    self._count(op, *cost)
                self.progress((q + 1) / len(self.ops), f"{op.kind} {op.protocol if op.kind in ('indent', 'withdraw') else ''}".strip())
        finally:
            self.writer.set_compression(self._compression())
            self.writer.close(self.solver_attrs())
        return self.writer.summary()

    # solver statistics in the attributes of results.h5: summed over branches (see
    # spongemem.protocol.branches), except the worst residual (the largest)
    COUNTS = ("relaxations", "unconverged_relaxations", "extended_relaxations",
              "capped_near_tolerance", "precon_stalls", "precon_restarts", "fire_given_up")

    def solver_attrs(self) -> dict:
        """This run's :func:`solver_attrs`."""
        counts = (self.relaxations, self.unconverged, self.extended, self.near_tolerance,
                  self.stalls, self.restarts, self.given_up)
        return solver_attrs(dict(zip(self.COUNTS, counts)), self.worst_residual,
                            self.compression_records, self.loading_curves, self.costs)

    def _evaluations(self):
        return self.sim.force_evaluations if self.sim is not None else 0

    def _count(self, op, t0, sim0, ev0, rx0, un0):
        evals = self._evaluations() - (ev0 if self.sim is sim0 else 0)
        c = self.costs.setdefault(op.step, [self.cfg.steps[op.step].type, 0.0, 0, 0, 0])
        c[1] += time.perf_counter() - t0
        c[2] += evals
        c[3] += self.relaxations - rx0
        c[4] += self.unconverged - un0

    def _execute(self, op, open_cycle, cycle):
        """One elementary operation; returns the open cycle and the next cycle index."""
        if op.kind == "compress":
            self._compress(op, op.value, "compress")
        elif op.kind == "release":
            self._compress(op, 0.0, "release")
        elif op.kind == "indent":      # the order of indents and withdraws: steps.check_ops
            open_cycle = self._indent(op, cycle)
        elif op.kind == "withdraw":
            self._withdraw(op, open_cycle)
            open_cycle = None
            cycle += 1
        elif op.kind == "hold":
            self._hold(op)
        elif op.kind == "friction":
            self._setting(op)
            self.sim.set_friction(op.value, bodies=op.flag)
            self.zero, self.reference = {}, None
            self._relax(self.cfg.solver.rtol)
        elif op.kind == "solver":
            self._setting(op)
        elif op.kind == "reset":
            self._new_sim()
            self._record(op.step, -1, "idle")
        return open_cycle, cycle

    def _setting(self, op):
        """The runner's part of a friction or solver operation (what a reset keeps)."""
        if op.kind == "friction":
            self.mu = op.value
        elif op.kind == "solver":
            self.mode = op.mode
            self.inertial = op.value or self.inertial
            self.depth_increment = op.increment or self.depth_increment
            self.plate_increment = op.plate or self.plate_increment

    def _compression(self):
        obs, self.compression_records = compression_of(self.writer.series(), self.loading_curves)
        return obs


def bending_period(net) -> float:
    """T_b = l^2 sqrt(rho A / EI) (s) of the network's rods: the time scale of the rate mode
    (:meth:`~spongemem.engine.Simulation.inertial_number` at unit strain rate)."""
    return Simulation(net, gravity=0.0, plates=False, floor=False).inertial_number(1.0)


def solver_attrs(counts: dict, worst: float, records, curves, costs: dict) -> dict:
    """The attributes of results.h5 that a run adds when it closes: the solver statistics
    (``counts`` by :attr:`Runner.COUNTS`, the worst residual over the force scale), the
    compression's first and last record, the loading curves (gamma at the start, first and
    last record, quasi-static) and per config step [step, type, wall time (s), force
    evaluations, relaxations, capped relaxations] from ``costs`` {step: [type, ...]}."""
    return {**counts, "worst_residual_over_force_scale": worst,
            "compression_records": list(records), "loading_curves": [list(c) for c in curves],
            "step_costs": [[k, *v] for k, v in sorted(costs.items())]}


def compression_of(ser, loading_curves):
    """Compression observables of the deepest loading curve that starts from gamma = 0, a
    quasi-static one where two are as deep (a rate curve carries the drag of the moving
    sample), and its first and last record; ``loading_curves`` are (gamma at the start, first
    record, last record, quasi-static) per compression."""
    best, key = None, None
    for g0, a, b, qs in loading_curves:
        a, b = int(a), int(b)
        k = (round(float(np.max(ser["gamma"][a:b + 1])), 9), bool(qs))
        if g0 == 0.0 and (key is None or k > key):
            best, key = (a, b), k
    if best is None:
        return {}, []
    a, b = best
    return compression_observables(ser["gamma"][a:b + 1], ser["sigma_plate"][a:b + 1]), list(best)


def make_runner(cfg: C.RunConfig, out, progress=None):
    """The runner of ``cfg``: the network simulation, or the reduced model of ``[model]``."""
    if cfg.model is not None:
        from spongemem.models.protocol import ModelRunner
        return ModelRunner(cfg, out, progress)
    return Runner(cfg, out, progress)


def run_config(cfg: C.RunConfig, out, progress=None) -> dict:
    """Run ``cfg`` into the run directory ``out``; returns the summary (also in summary.json)."""
    return make_runner(cfg, out, progress).run()
