"""Protocols: validated run configs (compress, indent, withdraw, hold, release, P1, P2, ...)
and the runner that executes them on a simulation, writing the run directory."""
from spongemem.protocol.config import RunConfig, example_config, load_config, parse_config
from spongemem.protocol.runner import Runner, build_network, run_config

__all__ = ["RunConfig", "Runner", "build_network", "example_config", "load_config",
           "parse_config", "run_config"]
