"""What the benchmarks (`benches/peers/compare.py`, `benches/triaxial/compare.py`,
`benches/triaxial/cycle_rate.py`, `benches/py_cycle.py`) ask of the host: the CPU's name, load
average, busy CPUs, waiting for an idle machine, and the small parsing helpers."""

from __future__ import annotations

import os
import re
import statistics
import time
from pathlib import Path

# A run starts once fewer than this many CPUs are busy with other work (or `--wait-idle` ran out).
IDLE_BUSY = 0.1


def cpu_name() -> str | None:
    """The CPU's model name from /proc/cpuinfo, or None where it does not say."""
    try:
        return next(
            ln.split(":", 1)[1].strip()
            for ln in Path("/proc/cpuinfo").read_text().splitlines()
            if ln.startswith("model name")
        )
    except (OSError, StopIteration):
        return None


def loadavg() -> list[float]:
    return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]


def cpu_ticks() -> tuple[int, int]:
    """Busy and total CPU ticks of the machine so far (first line of /proc/stat)."""
    f = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    return sum(f) - f[3] - f[4], sum(f)  # minus idle and iowait


def busy_cpus(seconds: float = 1.0) -> tuple[float, tuple[int, int]]:
    """How many CPUs were busy during `seconds` (nothing of ours runs then), and the last sample."""
    b0, t0 = cpu_ticks()
    time.sleep(seconds)
    b1, t1 = cpu_ticks()
    return (b1 - b0) / max(t1 - t0, 1) * (os.cpu_count() or 1), (b1, t1)


def wait_idle(limit: float) -> tuple[float, tuple[int, int]]:
    """Samples the busy CPUs each second until fewer than IDLE_BUSY are busy or `limit` seconds
    have passed; returns the last busy count and CPU-tick sample."""
    busy, ticks = busy_cpus()
    waited = 0.0
    while busy > IDLE_BUSY and waited < limit:
        busy, ticks = busy_cpus()
        waited += 1.0
    return busy, ticks


def kv(line: str) -> dict[str, str]:
    return dict(re.findall(r"(\w+)=(\S+)", line))


def median(xs: list[float]) -> float:
    return statistics.median(xs) if xs else float("nan")
