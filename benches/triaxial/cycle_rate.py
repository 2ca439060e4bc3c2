"""Cycles per second of pavegrid's triaxial workloads (issue 10): genesis + one load-unload test of
the report's presets (AG dry, AG with the SS20 grid, AG wet), whole processes of `pavegrid
triaxial --preset P --threads T`, for one or more builds side by side (runs interleaved: build A,
build B, build A, ... per repeat).

The rate is the model's cycles (genesis + consolidation + the test's legs, from the run's
triaxial.json) over the process' wall time (outputs included, as a user meets it).

Run: python3 benches/triaxial/cycle_rate.py --bin before=/path/pavegrid --bin after=target/release/pavegrid
         [--presets ag,ag-ss20,ag-wet] [--repeats 3] [--threads 1]
Prints the CPU and a Markdown table (median and min-max per build and preset, ratio to the first
build).
"""

import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import bench_host  # noqa: E402


def cpu_name() -> str:
    return bench_host.cpu_name() or "unknown CPU"


def model_cycles(out: Path) -> int:
    """Genesis, consolidation and every test leg's cycles of one run."""
    d = json.loads((out / "triaxial.json").read_text())
    r = d["result"]
    n = int(d["genesis"]["cycles"]) + int(r["consolidation_cycles"])
    for c in r["cycles"]:
        n += sum(int(x) for x in c["model_cycles"])
    return n


def one_run(binary: str, preset: str, threads: int) -> tuple[float, int, float]:
    """(wall s, model cycles, resilient modulus of the first cycle in MPa)."""
    with tempfile.TemporaryDirectory(prefix="pavegrid-rate-") as tmp:
        out = Path(tmp) / "run"
        cmd = [binary, "triaxial", "--preset", preset, "--threads", str(threads), "--out", str(out)]
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise SystemExit(f"{' '.join(cmd)} exited {p.returncode}:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
        d = json.loads((out / "triaxial.json").read_text())
        mr = d["result"]["cycles"][0]["resilient_modulus"] / 1e6
        return wall, model_cycles(out), mr


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", action="append", required=True, help="NAME=PATH of a pavegrid binary (repeatable)")
    ap.add_argument("--presets", default="ag,ag-ss20,ag-wet")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    bins = []
    for b in a.bin:
        name, sep, path = b.partition("=")
        if not sep or not name or not path:
            raise SystemExit(f"--bin {b!r}: expected NAME=PATH")
        if not Path(path).is_file():
            raise SystemExit(f"--bin {b!r}: no such file {path}")
        bins.append((name, path))
    if a.repeats < 1:
        raise SystemExit("--repeats must be >= 1")
    presets = [p for p in a.presets.split(",") if p]
    runs: dict[tuple[str, str], list[tuple[float, int, float]]] = {}
    for preset in presets:
        for r in range(a.repeats):
            for name, path in bins:
                res = one_run(path, preset, a.threads)
                runs.setdefault((preset, name), []).append(res)
                print(f"# {preset} {name} repeat {r + 1}: {res[0]:.2f} s, {res[1]} cycles, "
                      f"{res[1] / res[0]:.0f} cycles/s, M_r {res[2]:.2f} MPa", file=sys.stderr, flush=True)
    print(f"CPU: {cpu_name()}; --threads {a.threads}; {a.repeats} repeat(s), builds interleaved")
    print()
    print("| preset | build | cycles | wall s (median) | cycles/s (median, min-max) | ÷ first build | M_r cycle 1 (MPa) |")
    print("|---|---|---:|---:|---|---:|---:|")
    for preset in presets:
        base = None
        for name, _ in bins:
            rs = runs[(preset, name)]
            rates = [c / w for w, c, _ in rs]
            med = statistics.median(rates)
            base = med if base is None else base
            cyc = sorted({c for _, c, _ in rs})
            mrs = sorted({round(m, 4) for _, _, m in rs})
            print(f"| {preset} | {name} | {'/'.join(map(str, cyc))} | {statistics.median(w for w, _, _ in rs):.2f} | "
                  f"{med:.0f} ({min(rates):.0f}-{max(rates):.0f}) | {med / base:.3f} | {'/'.join(map(str, mrs))} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
