"""The cost of a short Python call into the engine: `Model.cycle(1)` on the two-grain model (issue 10's
target: <= 20 us per call, median of 400 calls), with rayon's global pool (the cycle runs on the calling
thread, no thread started) and with a model pool of one thread (a watched worker per call).

Run (after `pip install ./py`): python3 benches/py_cycle.py [--calls 400] [--repeats 5]
Prints the CPU, and per mode the median, 10th and 90th percentile per call (us) of each repeat.
"""

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py" / "tests"))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_host  # noqa: E402
from scenes import two_grains  # noqa: E402


def cpu_name() -> str:
    return bench_host.cpu_name() or "unknown CPU"


def per_call(threads: int | None, calls: int) -> list[float]:
    m, _, _ = two_grains(effective_modulus=29e9, stiffness_ratio=1.0, friction=0.4)
    m.set_threads(threads)
    m.cycle(10)
    out = []
    for _ in range(calls):
        t0 = time.perf_counter()
        m.cycle(1)
        out.append(time.perf_counter() - t0)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    print(f"cpu: {cpu_name()}")
    for label, threads in (("global pool (calling thread)", None), ("pool of 1 (watched worker)", 1)):
        for r in range(a.repeats):
            t = sorted(per_call(threads, a.calls))
            q = statistics.quantiles(t, n=10)
            print(
                f"{label}: repeat {r + 1}: median {statistics.median(t) * 1e6:.1f} us,"
                f" p10 {q[0] * 1e6:.1f} us, p90 {q[-1] * 1e6:.1f} us ({a.calls} calls)"
            )


if __name__ == "__main__":
    main()
