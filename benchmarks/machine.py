"""What a benchmark ran on: the CPU's model, clock and caches (Linux; less elsewhere).

Figures from different sessions are comparable only on the same machine: the same model of
virtual CPU ran the contact-dense 10 k-node step at 12.3 M node-steps/s one day and 20-21 M
another, so every benchmark prints this line with its figures.
"""
from __future__ import annotations

import os
from pathlib import Path
import platform


def _cpuinfo() -> dict:
    out = {}
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            k, _, v = line.partition(":")
            out.setdefault(k.strip(), v.strip())
    except OSError:
        pass
    return out


def _cache(level: str) -> str:
    """Size of the first cache of ``level`` ("2", "3") in sysfs, e.g. "512K", or ""."""
    base = Path("/sys/devices/system/cpu/cpu0/cache")
    for d in sorted(base.glob("index*")):
        try:
            if (d / "level").read_text().strip() == level:
                return (d / "size").read_text().strip()
        except OSError:
            continue
    return ""


def describe() -> str:
    """One line: model, current clock (MHz), L2 and L3 sizes, cores, Python."""
    info = _cpuinfo()
    model = info.get("model name") or platform.processor() or platform.machine()
    mhz = info.get("cpu MHz", "")
    caches = ", ".join(f"L{lv} {s}" for lv in ("2", "3") if (s := _cache(lv)))
    parts = [model, f"{float(mhz):.0f} MHz" if mhz else "", caches, f"{os.cpu_count()} cores",
             f"python {platform.python_version()}"]
    return ", ".join(p for p in parts if p)


if __name__ == "__main__":
    print(describe())
