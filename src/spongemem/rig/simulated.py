"""A simulated bench: the rig without hardware, for tests, CI and trying ``spongemem rig run``.

* The **sponge** (:class:`SimSponge`) is a frictional block chain
  (:class:`~spongemem.models.ChainModel`) under the indenter: the depth is the surface height
  minus the indenter's vertical coordinate, the chain gives F_ind (N) along that depth history,
  friction acts only from ``gamma_c`` on (below it the rods do not touch), and bringing the
  plates back to gamma = 0 erases the memory.  The plates feel the stand-in foam stress of
  :func:`spongemem.data.synthetic.stand_in_stress` times L0^2.
* The **multimeters** are PyMeasure's Keithley2000 driver on pyvisa-sim models of the two
  Keithley 2010s (``spongemem/rig/sim/keithley2010.yaml``, ``@sim`` backend): before each
  ``:READ?`` the bench sets the simulated instrument's reading (``SIM:VOLT``) to the sensor
  voltage of the sponge's force, ``V = F / gain + offset`` (the config's calibration) plus
  Gaussian noise of ``simulation.noise`` V.  :meth:`SimMultimeter.stop_answering` turns one into
  an instrument that never answers (its queries time out), for fault injection.
* The **stages** are :class:`~spongemem.rig.stages.SimulatedStage` on a virtual clock
  (:class:`~spongemem.rig.stages.SimClock`), so a run of simulated minutes takes seconds.

Everything it records is labelled SYNTHETIC: it is not a measurement.
"""
from __future__ import annotations

import numpy as np

from spongemem.data.synthetic import stand_in_stress
from spongemem.errors import InputError
from spongemem.rig.instruments import Multimeter, keithley, sim_library, visa_adapter, wrap
from spongemem.rig.stages import RealClock, SimClock, SimulatedStage

SIM_ADDRESSES = ("GPIB0::16::INSTR", "GPIB0::17::INSTR")
SILENT_ADDRESS = "GPIB0::30::INSTR"
NOTE = "SYNTHETIC: simulated rig (block-chain sponge, pyvisa-sim multimeters), not a measurement"


class SimSponge:
    """The sample of the simulated bench (see the module docstring).

    Parameters
    ----------
    cfg : the validated :class:`~spongemem.rig.config.RigRunConfig`.
    plate, indenter : the simulated stages; p_L0 : plate-stage position at gamma = 0 (m).
    """

    def __init__(self, cfg, plate: SimulatedStage, indenter: SimulatedStage, p_L0: float):
        from spongemem.models.chain import ChainModel

        sim, g = cfg.simulation, cfg.calibration.geometry
        try:
            self.model = ChainModel.from_params(dict(sim.model))
        except (TypeError, ValueError) as exc:
            raise InputError("simulation.model", f"not valid for a chain model ({exc})") from None
        self.mu, self.sim, self.cal = self.model.mu, sim, cfg.calibration
        self.plate, self.indenter, self.p_L0 = plate, indenter, p_L0
        self.L0, self.up = g.L0, g.indenter_axis == "up"
        self.s = 1.0 if g.plate_closing == "increasing" else -1.0
        self.area = g.plate_area or self.L0 ** 2
        self.rng = np.random.default_rng(sim.seed)
        self.dirty = False

    def forces(self) -> tuple[float, float]:
        """(F_ind, F_plate) in N at the stages' present (true) positions."""
        gamma = self.s * (self.plate.true_position() - self.p_L0) / self.L0
        if gamma <= 1e-9 and self.dirty:          # plates back at L0: the erase
            self.model.reset()
            self.dirty = False
        self.model.mu = self.mu if gamma >= self.sim.gamma_c else 0.0
        z = self.indenter.true_position()
        z = z if self.up else -z
        surface = self.sim.surface + self.sim.bulge * max(gamma, 0.0) * self.L0
        d = surface - z
        F = 0.0
        if d > 0 or self.model.I > 0:
            F = float(self.model.force([max(d, 0.0)], reset=False)[0])
            self.dirty = self.dirty or d > 0
        F_plate = float(stand_in_stress(max(gamma, 0.0), E=self.sim.plate_modulus)) * self.area
        return F, F_plate

    def volts(self, which: str) -> float:
        """Sensor voltage (V) of ``which`` ("indenter" or "plate"), with noise."""
        F_ind, F_plate = self.forces()
        sensor = getattr(self.cal.sensors, which)
        F = F_ind if which == "indenter" else F_plate
        return F / sensor.gain + sensor.offset + self.sim.noise * float(self.rng.standard_normal())


class SimMultimeter(Multimeter):
    """A Keithley 2010 on pyvisa-sim whose reading is ``source()`` (V), set before each read."""

    def __init__(self, name, instrument, address, source, timeout: float):
        super().__init__(name, instrument, address)
        self.source, self.timeout = source, timeout
        self.reads, self.fail_at = 0, None

    def stop_answering(self, after: int = 0) -> None:
        """Fault injection: after ``after`` more readings the instrument answers nothing."""
        self.fail_at = self.reads + int(after)

    def _go_silent(self):
        ad = self.inst.adapter
        ad.connection = ad.manager.open_resource(
            SILENT_ADDRESS, timeout=int(self.timeout * 1e3), read_termination="\n",
            write_termination="\n")

    def read(self) -> float:
        if self.fail_at is not None and self.reads >= self.fail_at:
            self.fail_at = None
            self._go_silent()
        try:
            self.inst.write(f"SIM:VOLT {self.source():.10e}")
        except Exception as exc:                  # noqa: BLE001
            raise wrap(self.where, exc) from None
        self.reads += 1
        return super().read()


def open_simulated(cfg):
    """The simulated bench of ``cfg`` (``backend = "simulated"``) as a
    :class:`~spongemem.rig.bench.Bench`."""
    from spongemem.rig.bench import Bench

    sim = cfg.simulation
    clock = RealClock() if sim.realtime else SimClock()
    stages = {}
    for key in ("indenter", "plate"):
        sc = getattr(cfg.stages, key)
        start = sc.position if sc.position is not None else (
            cfg.motion.park if key == "indenter" else sc.travel[0])
        lo, hi = sc.travel
        # hardware end stops a little beyond the software travel
        stages[key] = SimulatedStage(key, clock, start, sim.resolution,
                                     limits=(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo)))
    g = cfg.calibration.geometry
    p_L0 = g.plate_at_L0 if g.plate_at_L0 is not None else stages["plate"].true_position()
    sponge = SimSponge(cfg, stages["plate"], stages["indenter"], p_L0)
    meters = {}
    try:
        for key in ("indenter", "plate"):
            mc = getattr(cfg.multimeters, key)
            if mc.address not in SIM_ADDRESSES:
                raise InputError(f"multimeters.{key}.address", "the simulated bench has its "
                                 f"multimeters at {' and '.join(SIM_ADDRESSES)}")
            try:
                inst = keithley(visa_adapter(mc.address, sim_library(), mc.timeout))
            except Exception as exc:               # noqa: BLE001
                raise wrap(f"{key} multimeter ({mc.address})", exc) from None
            meters[key] = SimMultimeter(key, inst, mc.address,
                                        lambda k=key: sponge.volts(k), mc.timeout)
    except BaseException:
        for m in meters.values():
            m.close()
        raise
    return Bench(meters=meters, stages=stages, clock=clock, simulated=True, sponge=sponge)

