"""Run a reduced model through the same protocol steps as the simulator (``[model]`` in a
run config) and write the same run directory.

The models have no network, so the steps act on them as follows: ``indent`` / ``withdraw`` (and
P1, P2) drive the depth history in samples of ``model.step`` (m); ``compress`` sets the strain,
and friction acts only at or above ``model.gamma_c`` (below it, as in the paper, the rods do
not touch and the sample is elastic: mu = 0); ``release`` and ``reset`` erase the memory;
``friction`` sets the model's mu; ``hold`` does nothing (the models are rate-free).
"""
from __future__ import annotations

import math

import numpy as np

from spongemem.analysis.observables import cycle_observables
from spongemem.errors import InputError
from spongemem.models.block import BlockModel
from spongemem.models.chain import ChainModel
from spongemem.models.preisach import PreisachModel
from spongemem.results.rundir import PHASES, RunWriter, indenter_cycle, indenter_series

KINDS = {"block": BlockModel, "chain": ChainModel, "preisach": PreisachModel}


def build_model(mcfg):
    try:
        return KINDS[mcfg.kind].from_params(dict(mcfg.params))
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError("model.params", f"not valid for a {mcfg.kind} model ({exc})") from None


class ModelRunner:
    """Executes a config's operations on a reduced model (see the module docstring)."""

    def __init__(self, cfg, out, progress=None):
        from spongemem.protocol.steps import expand
        self.cfg, self.m = cfg, cfg.model
        self.model = build_model(self.m)
        self.mu = getattr(self.model, "mu", math.nan)
        self.ops = expand(cfg)
        self.progress = progress or (lambda f, t: None)
        self.names = [i.name for i in cfg.indenters]
        self.writer = RunWriter(out, cfg.model_dump(mode="json"), self.names, np.array([np.nan]),
                                attrs={"reduced_model": self.m.kind})
        self.gamma, self.t, self.depth = 0.0, 0.0, 0.0

    def _friction(self):
        if hasattr(self.model, "mu"):
            self.model.mu = self.mu if self.gamma >= self.m.gamma_c else 0.0

    def _drive(self, target, cycle, phase):
        step = self.m.step
        n = max(1, int(math.ceil(abs(target - self.depth) / step)))
        path = np.linspace(self.depth, target, n + 1)[1:]
        F = self.model.force(np.clip(path, 0.0, None), reset=False)
        self.writer.record_many(indenter_series(
            self.t + np.arange(1, n + 1, dtype=float), self.gamma, cycle, PHASES.index(phase),
            path, F, -path, len(self.names), step=0, tangential=0.0))
        self.t += n
        self.depth = float(target)

    def _mark(self, phase):
        """One record (no indenter data) for a strain step, so readers see the erase."""
        self.writer.record_many(indenter_series([self.t], self.gamma, -1, PHASES.index(phase),
                                                [np.nan], [np.nan], [np.nan], len(self.names)))

    def run(self) -> dict:
        cycle, first, protocol = 0, None, "indent"
        try:
            for q, op in enumerate(self.ops):
                if op.kind == "compress":
                    self.gamma = op.value
                    self._friction()
                    self._mark("compress")
                elif op.kind in ("release", "reset"):
                    self.gamma = 0.0
                    self.model.reset()
                    self._friction()
                    self._mark("release")
                elif op.kind == "friction":
                    if not hasattr(self.model, "mu"):
                        raise InputError(f"steps[{op.step}]", f"a {self.m.kind} model has no mu")
                    self.mu = op.value
                    self._friction()
                elif op.kind == "indent":
                    first, protocol = self.writer.records, op.protocol
                    self._drive(op.value, cycle, "load")
                elif op.kind == "withdraw":
                    if first is None:
                        raise InputError(f"steps[{op.step}]", "withdraw without an indent")
                    self._drive(0.0, cycle, "unload")
                    ser = self.writer.series()
                    last = self.writer.records
                    ob = cycle_observables(np.r_[0.0, ser["depth"][first:last, 0]],
                                           np.r_[0.0, ser["indenter_force"][first:last, 0, 1]])
                    for name in self.names:
                        self.writer.cycle(indenter_cycle(
                            index=cycle, protocol=protocol, indenter=name, gamma=self.gamma,
                            mu=self.mu, **ob, I_d_surface=float(self.model.surface_depth()),
                            first_record=first, last_record=last - 1))
                    cycle, first = cycle + 1, None
                self.progress((q + 1) / len(self.ops), op.kind)
        finally:
            self.writer.close()
        return self.writer.summary()
