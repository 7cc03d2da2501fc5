"""Rig control: the same protocol steps that drive the simulator drive the paper's bench
(section 2) - two motorized stages (plate: horizontal, indenter: vertical) and two Keithley
2010 multimeters reading the force sensors.

* :mod:`~spongemem.rig.config` - the rig config (addresses, calibration, motion, limits, steps).
* :mod:`~spongemem.rig.instruments` - the multimeters through PyMeasure's Keithley2000 driver.
* :mod:`~spongemem.rig.stages` - the Stage interface, the Newport ESP300 axis, a simulated stage.
* :mod:`~spongemem.rig.bench` - opening the instruments together; ``rig check``.
* :mod:`~spongemem.rig.runner` - executing the operations with the safety limits.
* :mod:`~spongemem.rig.record` - the streamed PyMeasure results file.
* :mod:`~spongemem.rig.analysis` - the record analysed as ``spongemem analyse`` does.
* :mod:`~spongemem.rig.simulated` - a bench without hardware (block-chain sponge, pyvisa-sim).
* :mod:`~spongemem.rig.session` - one run end to end (:func:`run_rig`).
"""
from spongemem.rig.config import EXAMPLE, RigRunConfig, load_rig_config, parse_rig_run_config
from spongemem.rig.session import RigResult, run_rig

__all__ = ["EXAMPLE", "RigResult", "RigRunConfig", "load_rig_config", "parse_rig_run_config",
           "run_rig"]
