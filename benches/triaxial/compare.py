#!/usr/bin/env python3
"""pavegrid beside Yade on the triaxial workload: AG genesis (no grid) + one 1 % load-unload cycle.

Runs, interleaved, ``--repeats`` times each (default 1):

    target/release/pavegrid triaxial --preset ag --threads 1 --out <tmp>
    yade -j1 -n -x benches/triaxial/yade_ag.py

timing each whole process (wall clock, and user + system CPU from os.wait4), and prints a
Markdown table: median seconds, model cycles, cycles/s, M_r, grains, porosity and the ratio
Yade ÷ pavegrid (also written to ``benches/triaxial/logs/table.md``; every run is appended to
``benches/triaxial/logs/results.jsonl``, its output kept in ``logs/``).

    python3 benches/triaxial/compare.py                 # the real thing, ~2-3 min
    python3 benches/triaxial/compare.py --small         # half-size box for both, a quick check

The pavegrid binary is built (``cargo build --release -p pavegrid-cli``) only if missing; Yade
comes from Debian (``apt-get install -y yade``). Timings are only meaningful on an idle machine:
the load average and the CPUs other work keeps busy before and during each run are recorded, as
in benches/peers/compare.py.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import bench_host  # noqa: E402
from bench_host import IDLE_BUSY, cpu_ticks, kv, loadavg, median, wait_idle  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
LOGS = HERE / "logs"
BIN = ROOT / "target" / "release" / "pavegrid"
YADE_SCRIPT = HERE / "yade_ag.py"
CODES = ("pavegrid", "yade")


def log(msg: str) -> None:
    print(msg, flush=True)


def cpu_name() -> str:
    return bench_host.cpu_name() or platform.processor() or "?"


def timed(cmd: list[str], out: Path, env: dict[str, str] | None = None) -> dict[str, object]:
    """Runs `cmd` (stdout+stderr to `out`), timing the whole process: wall, user+system CPU, RSS."""
    with out.open("w") as fh:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, cwd=ROOT, stdout=fh, stderr=subprocess.STDOUT, env=env)
        _, status, ru = os.wait4(p.pid, 0)
        wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    return {
        "rc": p.returncode,
        "wall_s": round(wall, 3),
        "cpu_s": round(ru.ru_utime + ru.ru_stime, 3),
        "user_s": round(ru.ru_utime, 3),
        "sys_s": round(ru.ru_stime, 3),
        "rss_kb": ru.ru_maxrss,
        "cmd": shlex.join(cmd),
    }


def ensure_pavegrid() -> Path:
    if BIN.exists():
        return BIN
    env = dict(os.environ)
    if "CMAKE" not in env:  # the bundled HDF5 needs CMake >= 3.26, as scripts/test.sh
        probe = [sys.executable, "-c", "import cmake, os; print(os.path.join(cmake.CMAKE_BIN_DIR, 'cmake'))"]
        q = subprocess.run(probe, capture_output=True, text=True)
        if q.returncode != 0:
            subprocess.run([sys.executable, "-m", "pip", "install", "-q", "cmake>=3.26", "ninja"], check=False)
            q = subprocess.run(probe, capture_output=True, text=True)
        if q.returncode == 0:
            env["CMAKE"] = q.stdout.strip()
            env["PATH"] = str(Path(env["CMAKE"]).parent) + os.pathsep + env.get("PATH", "")
            if shutil.which("ninja", path=env["PATH"]) or shutil.which("ninja"):
                env.setdefault("CMAKE_GENERATOR", "Ninja")
    log(f"{BIN} missing; building it: cargo build --release -p pavegrid-cli")
    p = subprocess.run(["cargo", "build", "--release", "-p", "pavegrid-cli"], cwd=ROOT, env=env)
    if p.returncode != 0 or not BIN.exists():
        raise SystemExit("compare.py: building pavegrid failed")
    return BIN


def small_spec(path: Path) -> Path:
    """The AG example spec with the vessel halved in every direction (as yade_ag.py --small)."""
    text = subprocess.run([str(BIN), "triaxial", "--example"], capture_output=True, text=True, check=True).stdout
    new, n = re.subn(r"size = \[0\.12, 0\.12, 0\.24\]", "size = [0.06, 0.06, 0.12]", text)
    if n != 1:
        raise SystemExit("compare.py: the example spec has no AG vessel size to halve")
    new = new.replace('name = "ag"', 'name = "ag-small"', 1)
    path.write_text(new)
    return path


def run_pavegrid(tag: str, small: bool) -> dict[str, object]:
    tmp = Path(tempfile.mkdtemp(prefix="pavegrid-triax-"))
    try:
        src = ["--preset", "ag"] if not small else [str(small_spec(tmp / "ag-small.toml"))]
        cmd = [str(BIN), "triaxial", *src, "--threads", "1", "--out", str(tmp / "out")]
        rec = timed(cmd, LOGS / f"{tag}.out")
        jf = tmp / "out" / "triaxial.json"
        if not jf.exists():
            tail = " | ".join((LOGS / f"{tag}.out").read_text().splitlines()[-3:])
            raise RuntimeError(f"pavegrid exited {rec['rc']} without triaxial.json: {tail}")
        shutil.copy(jf, LOGS / f"{tag}.triaxial.json")
        j = json.loads(jf.read_text())
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    g, r = j["genesis"], j["result"]
    c = r["cycles"][0]
    test_cycles = r["consolidation_cycles"] + sum(c["model_cycles"])
    # rc 1 = a published figure of the memo missed (the run itself completed); kept in the log.
    rec |= {
        "grains": g["grains"],
        "porosity": g["porosity_vessel"],
        "porosity_spheres": g["porosity"],
        "grain_grain_contacts": g["grain_grain_contacts"],
        "genesis_cycles": g["cycles"],
        "genesis_steps": {str(s["step"]): s["cycles"] for s in g["steps"]},
        "test_cycles": test_cycles,
        "cycles": g["cycles"] + test_cycles,
        "mr_mpa": c["resilient_modulus"] / 1e6,
        "q_peak_kpa": c["deviator_peak"] / 1e3,
        "eps_end": c["strain_end"],
        "dt0": r["time_step"],
        "checks_missed": [k.get("name", str(k)) for k in j.get("checks", []) if k.get("pass") is False],
    }
    return rec


def run_yade(tag: str, small: bool) -> dict[str, object]:
    yade = shutil.which("yade")
    if yade is None:
        raise RuntimeError("yade not found: apt-get install -y yade")
    env = dict(os.environ)
    env["PAVEGRID_BENCH_SMALL"] = "1" if small else "0"
    cmd = [yade, "-j1", "-n", "-x", str(YADE_SCRIPT)]
    rec = timed(cmd, LOGS / f"{tag}.out", env)
    text = (LOGS / f"{tag}.out").read_text()
    res = [ln for ln in text.splitlines() if ln.startswith("RESULT")]
    if rec["rc"] != 0 or not res:
        raise RuntimeError(f"Yade exited {rec['rc']}: " + " | ".join(text.splitlines()[-3:]))
    f = kv(res[-1])
    gen = kv(next((ln for ln in text.splitlines() if ln.startswith("GENESIS")), ""))
    tst = kv(next((ln for ln in text.splitlines() if ln.startswith("TEST")), ""))
    return rec | {
        "grains": int(f["grains"]),
        "porosity": float(f["porosity"]),
        "grain_grain_contacts": int(gen.get("grain_grain_contacts", -1)),
        "genesis_cycles": int(f["genesis_cycles"]),
        "genesis_steps": {"3": int(gen.get("relax_cycles", -1)), "4": int(gen.get("servo_cycles", -1))},
        "test_cycles": int(f["cycles"]) - int(f["genesis_cycles"]),
        "cycles": int(f["cycles"]),
        "mr_mpa": float(f["mr_mpa"]),
        "q_peak_kpa": float(tst.get("q_peak_kpa", "nan")),
        "eps_end": float(tst.get("eps_end", "nan")),
        "dt0": float(tst.get("dt0", "nan")),
        "script_seconds": float(f["seconds"]),
        "cloud_shrink": float(gen.get("cloud_shrink", "nan")),
    }


def deb(pkg: str) -> str:
    p = subprocess.run(["dpkg-query", "-W", "-f=${Version}", pkg], capture_output=True, text=True)
    return p.stdout.strip() or "?"


def table(results: list[dict], args: argparse.Namespace) -> str:
    git = subprocess.run(
        ["git", "-C", str(ROOT), "describe", "--always", "--dirty"], capture_output=True, text=True
    ).stdout.strip()
    out = [
        f"Triaxial peer benchmark, {dt.datetime.now().isoformat(timespec='seconds')} — {platform.node()}: "
        f"{cpu_name()}, {os.cpu_count()} logical CPUs, Linux {platform.release()}",
        "",
        f"pavegrid {git} (`triaxial --preset ag --threads 1`), Debian yade {deb('yade')} (`-j1`); "
        f"{args.repeats} repeat(s), runs interleaved; {'HALF-SIZE box (--small)' if args.small else 'AG box'}; "
        "whole processes timed (start-up, genesis, test, pavegrid's output files).",
        "",
        "Load average when the harness started (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in args.start_load) + ".",
        "",
        "Command: `" + shlex.join(["python3", "benches/triaxial/compare.py", *sys.argv[1:]]) + "`",
        "",
        "| code | runs | wall s (median) | CPU s (median) | model cycles (genesis + test) | cycles/s (wall) "
        "| M_r (MPa) | q at 1 % (kPa) | grains | porosity (box) | grain-grain contacts | Yade ÷ pavegrid (wall) "
        "| load avg before | busy CPUs before / others during |",
        "|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---|---|",
    ]

    def sel(code: str) -> list[dict]:
        return [r for r in results if r["code"] == code and r["ok"]]

    def med(code: str, key: str) -> float:
        return median([float(r[key]) for r in sel(code)])

    for code in CODES:
        rs = sel(code)
        nfail = sum(1 for r in results if r["code"] == code and not r["ok"])
        if not rs:
            out.append(f"| {code} | failed ({nfail}) | | | | | | | | | | | | |")
            continue
        ratio = "—" if code == "pavegrid" else f"{med('yade', 'wall_s') / med('pavegrid', 'wall_s'):.2f}×"
        cyc = f"{med(code, 'cycles'):.0f} ({med(code, 'genesis_cycles'):.0f} + {med(code, 'test_cycles'):.0f})"
        cps = median([float(r["cycles"]) / float(r["wall_s"]) for r in rs])
        loads = [float(r["load_before"][0]) for r in rs]
        busy = max(float(r["busy_cpus_before"]) for r in rs)
        during = max(float(r.get("others_busy_cpus_during", float("nan"))) for r in rs)
        fails = f" (+{nfail} failed)" if nfail else ""
        out.append(
            f"| {code} | {len(rs)}{fails} | {med(code, 'wall_s'):.2f} | {med(code, 'cpu_s'):.2f} | {cyc} | {cps:.0f} "
            f"| {med(code, 'mr_mpa'):.1f} | {med(code, 'q_peak_kpa'):.1f} | {med(code, 'grains'):.0f} "
            f"| {med(code, 'porosity'):.4f} | {med(code, 'grain_grain_contacts'):.0f} | {ratio} "
            f"| {min(loads):.2f}–{max(loads):.2f} | ≤ {busy:.2f} / ≤ {during:.2f} |"
        )
    if sel("pavegrid") and sel("yade"):
        per = (med("yade", "wall_s") / med("yade", "cycles")) / (med("pavegrid", "wall_s") / med("pavegrid", "cycles"))
        out += ["", f"Per model cycle (wall s / cycles), Yade ÷ pavegrid: {per:.2f}×."]
    busy = [float(r["busy_cpus_before"]) for r in results]
    busy += [float(r["others_busy_cpus_during"]) for r in results if "others_busy_cpus_during" in r]
    if busy and max(busy) > IDLE_BUSY:
        out += [
            "",
            f"**Not an idle machine**: other work kept up to {max(busy):.2f} CPUs busy before or during a run "
            f"(> {IDLE_BUSY}); treat these timings with care.",
        ]
    return "\n".join(out) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=1, help="runs per code (default 1)")
    ap.add_argument("--codes", default=",".join(CODES), help="subset of pavegrid,yade")
    ap.add_argument("--small", action="store_true", help="half-size box for both codes (a quick check)")
    ap.add_argument(
        "--wait-idle",
        type=float,
        default=0.0,
        metavar="S",
        help=f"before each run, wait up to S seconds for other work to keep <= {IDLE_BUSY} CPUs busy",
    )
    args = ap.parse_args()
    args.start_load = loadavg()
    codes = [c.strip() for c in args.codes.split(",") if c.strip()]
    if bad := [c for c in codes if c not in CODES]:
        raise SystemExit(f"--codes: unknown {bad}; known: {', '.join(CODES)}")
    if args.repeats < 1:
        raise SystemExit("--repeats must be >= 1")
    LOGS.mkdir(parents=True, exist_ok=True)
    if "pavegrid" in codes:
        ensure_pavegrid()
    if "yade" in codes and shutil.which("yade") is None:
        raise SystemExit("compare.py: yade not found; install it with\n    apt-get update && apt-get install -y yade")

    stamp = dt.datetime.now().strftime("%Y%m%dT%H%M%S")
    results: list[dict] = []
    jsonl = LOGS / "results.jsonl"
    for rep in range(args.repeats):
        for code in codes:
            tag = f"{code}_{'small' if args.small else 'ag'}_r{rep}"
            busy, ticks0 = wait_idle(args.wait_idle)
            load = loadavg()
            t0 = time.time()
            rec: dict[str, object] = {
                "stamp": stamp,
                "code": code,
                "repeat": rep,
                "small": args.small,
                "threads": 1,
                "cpu": cpu_name(),
                "load_before": load,
                "busy_cpus_before": round(busy, 3),
            }
            try:
                rec |= run_pavegrid(tag, args.small) if code == "pavegrid" else run_yade(tag, args.small)
                rec["ok"] = True
            except (RuntimeError, KeyError, ValueError, OSError, json.JSONDecodeError) as e:
                rec |= {"ok": False, "error": str(e)}
            elapsed = time.time() - t0
            rec["load_after"] = loadavg()
            rec["elapsed_s"] = round(elapsed, 3)
            if rec.get("cpu_s") is not None:
                busy_s = (cpu_ticks()[0] - ticks0[0]) / os.sysconf("SC_CLK_TCK")
                rec["others_busy_cpus_during"] = round(max(0.0, busy_s - float(rec["cpu_s"])) / elapsed, 3)
            results.append(rec)
            with jsonl.open("a") as fh:
                fh.write(json.dumps(rec) + "\n")
            if rec["ok"]:
                log(
                    f"{tag:<18} wall {rec['wall_s']:.2f} s  CPU {rec['cpu_s']:.2f} s  cycles {rec['cycles']}  "
                    f"M_r {float(rec['mr_mpa']):.1f} MPa  grains {rec['grains']}  "
                    f"porosity {float(rec['porosity']):.4f}  "
                    f"load {load[0]:.2f}, busy CPUs before {busy:.2f}, others during "
                    f"{rec.get('others_busy_cpus_during', float('nan')):.2f}"
                )
            else:
                log(f"{tag:<18} FAILED: {rec['error']} (log: benches/triaxial/logs/{tag}.out)")
    text = table(results, args)
    (LOGS / "table.md").write_text(text)
    print("\n" + text)
    log(f"table written to {(LOGS / 'table.md').relative_to(ROOT)}; every run in {jsonl.relative_to(ROOT)}")
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
