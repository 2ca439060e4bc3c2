#!/usr/bin/env python3
"""pavegrid beside LIGGGHTS and Yade on the peer DEM benchmark, in one run.

Uses the peer decks in ``benches/peers/decks/`` (or ``--peers DIR``) in place:
installs the peers from Debian if they are missing, makes and settles the packings once
(cached in ``benches/peers/data/``), builds pavegrid's runner (``benches/peer_runner.rs``),
then runs the matrix sizes x {1, 2} threads/ranks x repeats for the three codes, interleaved
so that a change of machine load hits all of them alike, and prints a Markdown table of
medians (also written to ``benches/peers/logs/table.md``; every run is appended to
``logs/results.jsonl`` and its output kept in ``logs/``).

    python3 benches/peers/compare.py                    # 5k and 20k, 3 repeats, ~8 min
    python3 benches/peers/compare.py --sizes 5k --steps 100 --repeats 1   # quick check
    python3 benches/peers/compare.py --sizes 20k,1m --codes pavegrid,liggghts --threads 1 \
        --settle 20 --steps 100 --final-rebuild      # 1,000,000 balls: the 20k packing tiled 5x5x2

A tiled size (``1m``: ``TILED``) is not settled: ``tile_packing.py`` copies the settled source
packing into a bigger box (``data/tiled<size>.data``, made on demand, ~250 MB, git-ignored);
pavegrid gets ``--box``, LIGGGHTS ``-var Lx/Ly/Lz``; Yade is not run on it (its ~19 kB per particle
would not fit).

Only the standard library is used here; the packing generator needs numpy and scipy (Debian's
python3-numpy / python3-scipy come with yade). Timings are only meaningful on an idle machine:
the load average and the CPUs other work keeps busy are recorded with each run and shown.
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
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from bench_host import IDLE_BUSY, cpu_name, cpu_ticks, kv, loadavg, median, wait_idle  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import tile_packing  # noqa: E402

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
DECKS = HERE / "decks"  # the peers' decks (copied from the project's shared/bench/peers/)
DATA = HERE / "data"
LOGS = HERE / "logs"
CODES = ("pavegrid", "liggghts", "yade")

# As run_all.sh and README.md of the peer decks.
SETTLE_STEPS = 200
BENCH_STEPS = {"5k": 2000, "20k": 1000, "100k": 200, "1m": 100}
PREP_STEPS = {"5k": 25000, "20k": 20000}
# Sizes made by tiling a settled size (no settle of their own): size -> (source size, NX, NY, NZ).
TILED = {"1m": ("20k", (5, 5, 2))}
# The wall box (m): x, y, z sides of [0, LX] x [0, LY] x [0, LZ].
Box = tuple[float, float, float]
SKIN = 0.002  # LIGGGHTS neighbor skin and pavegrid skin (m)
VERLET = 0.001  # Yade verletDist (m) = SKIN / 2
GFAC = 50.0
# Other work keeping more CPUs than this busy just before or during a run marks it as not from an
# idle machine (the load average lags by minutes and counts our own previous runs).


def log(msg: str) -> None:
    print(msg, flush=True)


def size_count(size: str) -> int:
    m = re.fullmatch(r"(\d+)([km]?)", size)
    if not m:
        raise SystemExit(f"--sizes: `{size}` is not a size like 5k, 20k, 1m or 5000")
    return int(m.group(1)) * {"": 1, "k": 1000, "m": 1000_000}[m.group(2)]


def run(cmd: list[str] | str, out: Path | None = None) -> subprocess.CompletedProcess[str]:
    """Runs a command (a string: through the shell), its stdout+stderr going to `out` and returned."""
    shell = isinstance(cmd, str)
    p = subprocess.run(cmd, shell=shell, text=True, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
    if out is not None:
        out.write_text(p.stdout)
    return p


def fail(msg: str, p: subprocess.CompletedProcess[str] | None = None) -> None:
    tail = "\n".join(p.stdout.splitlines()[-30:]) if p is not None else ""
    raise SystemExit(f"compare.py: {msg}\n{tail}")


# ---------------------------------------------------------------------------- set-up


def ensure_peers(install: bool) -> None:
    missing = [t for t in ("liggghts", "yade", "mpirun") if shutil.which(t) is None]
    if not Path("/usr/bin/time").exists():
        missing.append("/usr/bin/time")
    if not missing:
        return
    cmd = "apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y liggghts yade time"
    if not install or os.geteuid() != 0:
        raise SystemExit(f"compare.py: missing {', '.join(missing)}; install them with\n    {cmd}")
    log(f"installing the peers ({', '.join(missing)} missing): {cmd}")
    p = run(cmd, LOGS / "apt-install.out")
    if p.returncode != 0:
        fail("apt-get failed (log: benches/peers/logs/apt-install.out)", p)


def numpy_python() -> str:
    """A Python with numpy and scipy for gen_packing.py (installing them with pip if none has)."""
    for py in (sys.executable, "/usr/bin/python3", shutil.which("python3") or ""):
        if py and subprocess.run([py, "-c", "import numpy, scipy"], capture_output=True).returncode == 0:
            return py
    log("no Python with numpy and scipy; installing them with pip")
    p = run([sys.executable, "-m", "pip", "install", "-q", "numpy", "scipy"])
    if p.returncode != 0:
        fail("pip install numpy scipy failed", p)
    return sys.executable


def box_length(pack: Path) -> float:
    with pack.open() as f:
        title = f.readline()
    m = re.search(r"L=([0-9.eE+-]+)", title)
    if not m:
        raise SystemExit(f"compare.py: {pack}: no `L=` in the title line")
    return float(m.group(1))


def is_cube(box: Box) -> bool:
    return box[0] == box[1] == box[2]


def ensure_tiled(size: str, peers: Path, regenerate: bool) -> tuple[Path, Box]:
    """data/tiled<size>.data: the settled source size's packing tiled (tile_packing.py)."""
    src_size, tile = TILED[size]
    src, src_box = ensure_packing(src_size, peers, regenerate)
    out = DATA / f"tiled{size}.data"
    if regenerate or not out.exists() or out.stat().st_mtime < src.stat().st_mtime:
        log(f"[{size}] tiling settled{src_size}.data {tile[0]}x{tile[1]}x{tile[2]} (tile_packing.py) ...")
        tile_packing.write_tiled(tile_packing.read_packing(src), out, src_box[0], tile)
    with out.open() as f:
        m = re.search(r"box=([^ ]+)", f.readline())
    if not m:
        raise SystemExit(f"compare.py: {out}: no `box=` in the title line (remove it to remake it)")
    lx, ly, lz = (float(x) for x in m.group(1).split(","))
    return out, (lx, ly, lz)


def ensure_packing(size: str, peers: Path, regenerate: bool) -> tuple[Path, Box]:
    """data/pack<size>.data (gen_packing.py) and data/settled<size>.data (LIGGGHTS settle)."""
    if size in TILED:
        return ensure_tiled(size, peers, regenerate)
    pack, settled = DATA / f"pack{size}.data", DATA / f"settled{size}.data"
    if regenerate:
        for f in (pack, settled):
            f.unlink(missing_ok=True)
    if not pack.exists():
        log(f"[{size}] generating the packing (gen_packing.py) ...")
        tmp = pack.with_suffix(".data.tmp")
        p = run(
            [numpy_python(), str(peers / "gen_packing.py"), str(size_count(size)), str(tmp)],
            LOGS / f"gen{size}.out",
        )
        if p.returncode != 0:
            fail(f"gen_packing.py failed (log: benches/peers/logs/gen{size}.out)", p)
        tmp.rename(pack)
        settled.unlink(missing_ok=True)
    length = box_length(pack)
    if not settled.exists():
        nhigh = PREP_STEPS.get(size, 20000)
        log(f"[{size}] settling it in LIGGGHTS under {GFAC:g} g ({nhigh} steps, not timed) ...")
        tmp = DATA / f"settled{size}.tmp.data"
        cmd = [
            "liggghts",
            "-in",
            str(peers / "in.prep.liggghts"),
            "-log",
            "none",
            "-var",
            "data",
            str(pack),
            "-var",
            "L",
            repr(length),
            "-var",
            "nhigh",
            str(nhigh),
            "-var",
            "nlow",
            "0",
            "-var",
            "gfac",
            f"{GFAC:g}",
            "-var",
            "skin",
            str(SKIN),
            "-var",
            "out",
            str(tmp),
        ]
        p = run(cmd, LOGS / f"prep{size}.out")
        if p.returncode != 0 or not tmp.exists():
            fail(f"LIGGGHTS settle failed (log: benches/peers/logs/prep{size}.out)", p)
        tmp.rename(settled)
    return settled, (length, length, length)


def build_runner() -> Path:
    env = dict(os.environ)
    if "CMAKE" not in env:
        # The bundled HDF5 needs CMake >= 3.26 (Debian bookworm has 3.25); as scripts/test.sh.
        probe = [sys.executable, "-c", "import cmake, os; print(os.path.join(cmake.CMAKE_BIN_DIR, 'cmake'))"]
        q = subprocess.run(probe, capture_output=True, text=True)
        if q.returncode != 0:
            subprocess.run([sys.executable, "-m", "pip", "install", "-q", "cmake>=3.26"], check=False)
            q = subprocess.run(probe, capture_output=True, text=True)
        if q.returncode == 0:
            env["CMAKE"] = q.stdout.strip()
    log("building pavegrid's runner: cargo bench --bench peer_runner --no-run ...")
    cmd = ["cargo", "bench", "--bench", "peer_runner", "--no-run", "--message-format=json-render-diagnostics"]
    p = subprocess.run(cmd, cwd=ROOT, env=env, text=True, stdout=subprocess.PIPE)
    exe = None
    for line in p.stdout.splitlines():
        try:
            msg = json.loads(line)
        except json.JSONDecodeError:
            continue
        if msg.get("reason") == "compiler-artifact" and msg.get("target", {}).get("name") == "peer_runner":
            exe = msg.get("executable") or exe
    if p.returncode != 0 or exe is None:
        raise SystemExit("compare.py: building the runner failed (cargo's messages above)")
    return Path(exe)


# ---------------------------------------------------------------------------- one run each


def time_v(files: list[Path]) -> tuple[int, float]:
    """Summed peak RSS (kB) and user+system CPU (s) of /usr/bin/time -v reports."""
    rss, cpu = 0, 0.0
    for f in files:
        t = f.read_text()
        rss += int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", t).group(1))  # type: ignore[union-attr]
        for k in ("User", "System"):
            cpu += float(re.search(rf"{k} time \(seconds\): ([0-9.]+)", t).group(1))  # type: ignore[union-attr]
    return rss, cpu


def run_pavegrid(
    exe: Path, data: Path, box: Box, p: int, ns: int, nb: int, tag: str, final_rebuild: bool = False
) -> dict[str, object]:
    tf = LOGS / f"{tag}.time"
    cmd = [
        "/usr/bin/time",
        "-v",
        "-o",
        str(tf),
        str(exe),
        str(data),
        *(["--length", repr(box[0])] if is_cube(box) else ["--box", *map(repr, box)]),
        "--threads",
        str(p),
        "--settle",
        str(ns),
        "--steps",
        str(nb),
        "--skin",
        str(SKIN),
        "--gravity-factor",
        f"{GFAC:g}",
        *(["--final-rebuild"] if final_rebuild else []),
    ]
    r = run(cmd, LOGS / f"{tag}.out")
    res = [ln for ln in r.stdout.splitlines() if ln.startswith("RESULT")]
    if r.returncode != 0 or not res:
        raise RuntimeError(f"pavegrid exited {r.returncode}: " + " | ".join(r.stdout.splitlines()[-3:]))
    f = kv(res[-1])
    rss, cpu = time_v([tf])
    check = next((ln for ln in r.stdout.splitlines() if ln.startswith("CHECK")), "")
    memory = next((ln for ln in r.stdout.splitlines() if ln.startswith("MEMORY")), "")
    return {
        "wall_s": float(f["wall"]),
        "pss": float(f["particle_steps_per_s"]),
        "z_start": float(f["Z_pp_start"]),
        "z_end": float(f["Z_pp_end"]),
        "rss_kb": rss,
        "self_hwm_kb": int(f["peak_rss_kB"]),
        "cpu_timed_s": float(f["cpu"]),
        "cpu_total_s": cpu,
        "tracked_pairs": int(f["tracked_pairs_end"]),
        "wall_contacts": int(f["wall_contacts_end"]),
        "ke_start": float(f["KE_start"]),
        "ke_end": float(f["KE_end"]),
        "check": check,
        "memory": memory,
        "cmd": shlex.join(cmd[4:]),
    }


THERMO = re.compile(r"^\s+(\d+)\s+(\d+)\s+([-0-9.eE+]+)\s+([0-9.eE+-]+)\s+([0-9.eE+-]+)\s*$")


def run_liggghts(
    peers: Path, data: Path, box: Box, p: int, ns: int, nb: int, tag: str
) -> dict[str, object]:
    for old in LOGS.glob(f"{tag}.time.*"):
        old.unlink()
    sides = f"-var L {box[0]!r}" if is_cube(box) else f"-var Lx {box[0]!r} -var Ly {box[1]!r} -var Lz {box[2]!r}"
    lig = (
        f"liggghts -in {shlex.quote(str(peers / 'in.liggghts'))} -log none "
        f"-var data {shlex.quote(str(data))} "
        f"{sides} -var nsettle {ns} -var nbench {nb} -var skin {SKIN} -var gfac {GFAC:g}"
    )
    # One /usr/bin/time per rank (the peak RSS is summed over ranks), as run_all.sh.
    inner = f"/usr/bin/time -v -o {shlex.quote(str(LOGS / tag))}.time.$OMPI_COMM_WORLD_RANK {lig}"
    cmd = ["mpirun", "--allow-run-as-root", "-np", str(p), "sh", "-c", inner]
    r = run(cmd, LOGS / f"{tag}.out")
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", r.stdout)
    if r.returncode != 0 or not loop or int(loop[-1][2]) != nb:
        raise RuntimeError(f"LIGGGHTS exited {r.returncode}: " + " | ".join(r.stdout.splitlines()[-3:]))
    t, _, steps, n = loop[-1]
    # The timed run's thermo block: its first line is step NS, its last step NS+NB.
    thermo = [m for m in (THERMO.match(ln) for ln in r.stdout.splitlines()) if m]
    by_step = {int(m.group(1)): float(m.group(4)) for m in thermo}
    ke = {int(m.group(1)): float(m.group(3)) for m in thermo}
    rss, cpu = time_v(sorted(LOGS.glob(f"{tag}.time.*")))
    mem = re.findall(r"Memory usage per processor = ([0-9.]+) Mbytes", r.stdout)
    neigh = re.findall(r"Total # of neighbors = (\d+)", r.stdout)
    builds = re.findall(r"Neighbor list builds = (\d+)", r.stdout)
    return {
        "wall_s": float(t),
        "pss": int(n) * int(steps) / float(t),
        "z_start": by_step.get(ns, float("nan")),
        "z_end": by_step.get(ns + nb, float("nan")),
        "ke_start": ke.get(ns, float("nan")),
        "ke_end": ke.get(ns + nb, float("nan")),
        "rss_kb": rss,
        "cpu_total_s": cpu,
        "own_mem_mb_per_proc": float(mem[-1]) if mem else None,
        "tracked_pairs": int(neigh[-1]) if neigh else None,
        "neighbor_builds_timed": int(builds[-1]) if builds else None,
        "cmd": f"mpirun --allow-run-as-root -np {p} {lig}",
    }


def run_yade(peers: Path, data: Path, box: Box, p: int, ns: int, nb: int, tag: str) -> dict[str, object]:
    if not is_cube(box):
        raise RuntimeError("bench_yade.py takes a cube only")
    length = box[0]
    tf = LOGS / f"{tag}.time"
    cmd = [
        "/usr/bin/time",
        "-v",
        "-o",
        str(tf),
        "yade",
        f"-j{p}",
        "-n",
        "-x",
        str(peers / "bench_yade.py"),
        str(data),
        repr(length),
        str(ns),
        str(nb),
        str(VERLET),
        f"{GFAC:g}",
    ]
    r = run(cmd, LOGS / f"{tag}.out")
    res = [ln for ln in r.stdout.splitlines() if ln.startswith("RESULT")]
    if r.returncode != 0 or not res:
        raise RuntimeError(f"Yade exited {r.returncode}: " + " | ".join(r.stdout.splitlines()[-3:]))
    f = kv(res[-1])
    rss, cpu = time_v([tf])
    return {
        "wall_s": float(f["wall"]),
        "pss": float(f["particle_steps_per_s"]),
        "z_start": float(f["Z_pp_start"]),
        "z_end": float(f["Z_pp_end"]),
        "rss_kb": rss,
        "cpu_timed_s": float(f["cpu"]),
        "cpu_total_s": cpu,
        "tracked_pairs": int(f["interactions_incl_potential"]),
        "wall_contacts": int(f["wall_contacts_end"]),
        "threads_reported": int(f["threads"]),
        "cmd": shlex.join(cmd[4:]),
    }


# ---------------------------------------------------------------------------- the table


def fmt_e(x: float) -> str:
    """Particle-steps/s in millions, three significant digits."""
    return f"{x / 1e6:.3g}" if x == x else "n/a"


def table(
    results: list[dict], sizes: list[str], threads: list[int], codes: list[str], header: list[str]
) -> str:
    def sel(size: str, p: int, code: str) -> list[dict]:
        return [
            r for r in results if r["size"] == size and r["threads"] == p and r["code"] == code and r["ok"]
        ]

    def med(size: str, p: int, code: str, key: str) -> float:
        return median([float(r[key]) for r in sel(size, p, code)])

    out = list(header)
    out += [
        "",
        "| N | threads / ranks | code | 10⁶ particle-steps/s (median) | min–max | runs | peak RSS (MB) "
        "| bytes / particle | pavegrid ÷ code | own speedup 1→2 | contacts / particle start → end "
        "| load avg before (1 min) | busy CPUs: before / others during |",
        "|---:|---:|---|---:|---|---:|---:|---:|---:|---:|---|---|---|",
    ]
    for size in sizes:
        n = size_count(size)
        for p in threads:
            for code in codes:
                rs = sel(size, p, code)
                failed = [
                    r
                    for r in results
                    if r["size"] == size and r["threads"] == p and r["code"] == code and not r["ok"]
                ]
                if not rs:
                    out.append(f"| {n} | {p} | {code} | failed ({len(failed)}) | | 0 | | | | | | | |")
                    continue
                pss = [float(r["pss"]) for r in rs]
                rss = med(size, p, code, "rss_kb")
                ratio = med(size, p, "pavegrid", "pss") / median(pss)
                ratio_s = "—" if code == "pavegrid" else f"{ratio:.2f}×"
                sp = ""
                if p != threads[0] and sel(size, threads[0], code):
                    sp = f"{median(pss) / med(size, threads[0], code, 'pss'):.2f}×"
                loads = [float(r["load_before"][0]) for r in rs]
                busy = max(float(r["busy_cpus_before"]) for r in rs)
                during = max(float(r.get("others_busy_cpus_during", "nan")) for r in rs)
                z = f"{med(size, p, code, 'z_start'):.3f} → {med(size, p, code, 'z_end'):.3f}"
                fails = f" (+{len(failed)} failed)" if failed else ""
                out.append(
                    f"| {n} | {p} | {code} | {fmt_e(median(pss))} | {fmt_e(min(pss))}–{fmt_e(max(pss))} "
                    f"| {len(rs)}{fails} | {rss / 1024:.1f} | {rss * 1024 / n:.0f} | {ratio_s} | {sp} | {z} "
                    f"| {min(loads):.2f}–{max(loads):.2f} | ≤ {busy:.2f} / ≤ {during:.2f} |"
                )
    # Is it the same system? What each code sees at the start and end of its timed steps.
    out += [
        "",
        f"Same system? Medians at {threads[0]} thread(s)/rank(s), at the start → end of the timed "
        "steps (sphere-sphere contacts: overlap > 0; KE: translational; tracked pairs: "
        "pavegrid's contact list, LIGGGHTS' neighbour list, Yade's interactions incl. potential ones):",
        "",
        "| N | code | contacts / particle | sphere-wall contacts (end) | KE (J) | tracked pairs (end) |",
        "|---:|---|---|---:|---|---:|",
    ]

    def cell(size: str, code: str, key: str, f: str) -> str:
        v = (
            med(size, threads[0], code, key)
            if all(key in r and r[key] is not None for r in sel(size, threads[0], code))
            else float("nan")
        )
        return format(v, f) if v == v else "n/a"

    for size in sizes:
        for code in codes:
            if not sel(size, threads[0], code):
                continue
            out.append(
                f"| {size_count(size)} | {code} | {cell(size, code, 'z_start', '.3f')} → "
                f"{cell(size, code, 'z_end', '.3f')} | {cell(size, code, 'wall_contacts', '.0f')} | "
                f"{cell(size, code, 'ke_start', '.4g')} → {cell(size, code, 'ke_end', '.4g')} | "
                f"{cell(size, code, 'tracked_pairs', '.0f')} |"
            )
    # Memory per particle beyond the fixed cost of the process, from the two largest sizes.
    if len(sizes) >= 2:
        a, b = sorted(sizes, key=size_count)[-2:]
        na, nb_ = size_count(a), size_count(b)
        out += [
            "",
            f"Marginal memory per particle between N = {na} and {nb_} "
            "(Δ peak RSS / ΔN, bytes; removes the fixed cost of binaries, MPI, Python):",
            "",
        ]
        out += ["| threads / ranks | " + " | ".join(codes) + " |", "|---:|" + "---:|" * len(codes)]
        for p in threads:
            cells = []
            for code in codes:
                d = (med(b, p, code, "rss_kb") - med(a, p, code, "rss_kb")) * 1024 / (nb_ - na)
                cells.append(f"{d:.0f}" if d == d else "n/a")
            out.append(f"| {p} | " + " | ".join(cells) + " |")
    busy = [float(r["busy_cpus_before"]) for r in results]
    busy += [float(r["others_busy_cpus_during"]) for r in results if "others_busy_cpus_during" in r]
    idle = not busy or max(busy) <= IDLE_BUSY
    out += targets(sizes, threads, codes, med, idle)
    if not idle:
        out += [
            "",
            f"**Not an idle machine**: other work kept up to {max(busy):.2f} CPUs busy before or during a "
            f"run (> {IDLE_BUSY}); these timings, above all the two-thread ones, are not valid.",
        ]
    out += [
        "",
        "Load averages include the harness's own previous runs, so they stay near 1-2 on an idle machine; "
        "'busy CPUs before' is sampled over the 1 s before each run (nothing of ours runs then), "
        "'others during' is the machine's busy CPU time during the run minus the benchmarked "
        "processes' own (/usr/bin/time), per second.",
    ]
    return "\n".join(out) + "\n"


def targets(
    sizes: list[str],
    threads: list[int],
    codes: list[str],
    med: Callable[[str, int, str, str], float],
    idle: bool,
) -> list[str]:
    """The issue's targets, measured (only meaningful on an idle machine)."""
    if "pavegrid" not in codes:
        return []
    out = ["", "Targets (issue): measured, met?", ""]

    def mark(ok: bool) -> str:
        return ("met" if ok else "**not met**") + ("" if idle else " (not valid: the machine was not idle)")

    # A tiled size: per thread within 25 % of its source size's rate, at most 1 kB per ball.
    for size in sizes:
        src = TILED.get(size, ("",))[0]
        for p in threads:
            r = med(size, p, "pavegrid", "pss") / med(src, p, "pavegrid", "pss") if src in sizes else float("nan")
            if r == r:
                out.append(
                    f"* {size}, {p} thread(s): pavegrid's particle-steps/s ÷ its {src} figure = {r:.2f} "
                    f"(target ≥ 0.75, within 25 %): {mark(r >= 0.75)}"
                )
            b = med(size, p, "pavegrid", "rss_kb") * 1024 / size_count(size) if src else float("nan")
            if b == b:
                ok = "met" if b <= 1000 else "**not met**"
                out.append(f"* {size}, {p} thread(s): pavegrid peak RSS per ball {b:.0f} B (target ≤ 1000 B): {ok}")
    if "liggghts" not in codes:
        return out if len(out) > 3 else []

    p1 = threads[0]
    for size in sizes:
        r = med(size, p1, "pavegrid", "pss") / med(size, p1, "liggghts", "pss")
        if r == r:
            out.append(
                f"* {size}, {p1} thread: pavegrid ÷ LIGGGHTS = {r:.2f}× (target ≥ 1.0×): {mark(r >= 1.0)}"
            )
    big = max(sizes, key=size_count)
    if len(threads) > 1:
        sp = med(big, threads[1], "pavegrid", "pss") / med(big, p1, "pavegrid", "pss")
        if sp == sp:
            out.append(
                f"* {big}, pavegrid's own speedup {p1}→{threads[1]} threads = {sp:.2f}× "
                f"(target ≥ 1.8×, idle machine): {mark(sp >= 1.8)}"
            )
    for size in sizes:
        for p in threads:
            a, b = med(size, p, "pavegrid", "rss_kb"), med(size, p, "liggghts", "rss_kb")
            if a == a and b == b:
                n = size_count(size)
                out.append(
                    f"* {size}, {p} thread(s)/rank(s): peak memory per particle {a * 1024 / n:.0f} B vs "
                    f"LIGGGHTS {b * 1024 / n:.0f} B (target ≤): {mark(a <= b)}"
                )
    return out


def machine_header(args: argparse.Namespace, steps: dict[str, int]) -> list[str]:
    cpu = cpu_name() or ""
    git = run(["git", "-C", str(ROOT), "describe", "--always", "--dirty"]).stdout.strip()

    def deb(pkg: str) -> str:  # the Debian package version (`liggghts -h` would write log.liggghts)
        return run(["dpkg-query", "-W", "-f=${Version}", pkg]).stdout.strip() or "?"

    return [
        f"Peer benchmark, {dt.datetime.now().isoformat(timespec='seconds')} — {platform.node()}: {cpu}, "
        f"{os.cpu_count()} logical CPUs, Linux {platform.release()}",
        "",
        f"pavegrid {git}, Debian liggghts {deb('liggghts')} (LIGGGHTS-PUBLIC 3.8.0), yade {deb('yade')}, "
        f"Open MPI {deb('openmpi-bin')}; {args.repeats} repeat(s), runs interleaved; "
        f"NS = {args.settle} untimed + NB timed steps ("
        + ", ".join(f"{s}: NB = {steps[s]}" for s in args.sizes)
        + "), dt = 1e-6 s, 50 g, skin 2 mm.",
        "",
        "Load average when the harness started (1, 5, 15 min): "
        + ", ".join(f"{x:.2f}" for x in args.start_load)
        + ".",
        "",
        "Command: `" + shlex.join(["python3", "benches/peers/compare.py", *sys.argv[1:]]) + "`",
    ]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", default="5k,20k", help="comma-separated sizes (default 5k,20k)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per code, size and thread count (default 3)")
    ap.add_argument("--threads", default="1,2", help="thread/rank counts (default 1,2)")
    ap.add_argument("--codes", default=",".join(CODES), help="subset of pavegrid,liggghts,yade")
    ap.add_argument("--settle", type=int, default=SETTLE_STEPS, help="untimed warm-up steps (default 200)")
    ap.add_argument(
        "--steps", type=int, help="timed steps for every size (default 2000 for 5k, 1000 for 20k)"
    )
    ap.add_argument(
        "--peers",
        type=Path,
        default=DECKS,
        help="the peer decks (default benches/peers/decks)",
    )
    ap.add_argument("--runner", type=Path, help="a built peer_runner executable (default: build it)")
    ap.add_argument("--no-install", action="store_true", help="do not apt-get install missing peers")
    ap.add_argument("--regenerate", action="store_true", help="remake the packings even if cached")
    ap.add_argument(
        "--final-rebuild",
        action="store_true",
        help="pavegrid: one more contact detection after the timed steps (in its peak memory)",
    )
    ap.add_argument(
        "--wait-idle",
        type=float,
        default=0.0,
        metavar="S",
        help=f"before each run, wait up to S seconds for other work to keep <= {IDLE_BUSY} CPUs busy",
    )
    ap.add_argument(
        "--readme",
        action="store_true",
        help="also put the table into benches/README.md (between its peer-table markers)",
    )
    args = ap.parse_args()
    args.start_load = loadavg()
    args.sizes = [s.strip() for s in args.sizes.split(",") if s.strip()]
    threads = [int(t) for t in args.threads.split(",")]
    codes = [c.strip() for c in args.codes.split(",") if c.strip()]
    if bad := [c for c in codes if c not in CODES]:
        raise SystemExit(f"--codes: unknown {bad}; known: {', '.join(CODES)}")
    if args.repeats < 1 or any(t < 1 for t in threads):
        raise SystemExit("--repeats and --threads must be >= 1")
    peers = args.peers.resolve()
    for f in ("gen_packing.py", "in.prep.liggghts", "in.liggghts", "bench_yade.py"):
        if not (peers / f).exists():
            raise SystemExit(f"compare.py: {peers / f} not found (pass --peers)")
    DATA.mkdir(parents=True, exist_ok=True)
    LOGS.mkdir(parents=True, exist_ok=True)

    ensure_peers(not args.no_install)
    systems = {s: ensure_packing(s, peers, args.regenerate) for s in args.sizes}
    exe = args.runner.resolve() if args.runner else (build_runner() if "pavegrid" in codes else None)
    steps = {s: args.steps or BENCH_STEPS.get(s, 1000) for s in args.sizes}
    checks = []
    if exe is not None:
        r = run([str(exe), "--check-restitution"])
        checks = [ln for ln in r.stdout.splitlines() if ln.startswith("CHECK")]
    if "liggghts" in codes:
        r = run(
            ["liggghts", "-in", str(HERE / "in.restitution.liggghts"), "-log", "none"],
            LOGS / "restitution_liggghts.out",
        )
        checks += [ln for ln in r.stdout.splitlines() if ln.startswith("CHECK")]
    for c in checks:
        log(c)

    stamp = dt.datetime.now().strftime("%Y%m%dT%H%M%S")
    results: list[dict] = []
    jsonl = LOGS / "results.jsonl"
    for size in args.sizes:
        data, box = systems[size]
        for rep in range(args.repeats):
            for p in threads:
                for code in codes:
                    if code == "yade" and size in TILED:
                        continue  # a cube only, and ~19 kB per particle
                    tag = f"{code}_{size}_p{p}_r{rep}"
                    busy, ticks0 = wait_idle(args.wait_idle)
                    load = loadavg()
                    t0 = time.time()
                    rec: dict[str, object] = {
                        "stamp": stamp,
                        "size": size,
                        "n": size_count(size),
                        "code": code,
                        "threads": p,
                        "repeat": rep,
                        "settle": args.settle,
                        "steps": steps[size],
                        "load_before": load,
                        "busy_cpus_before": round(busy, 3),
                    }
                    try:
                        if code == "pavegrid":
                            assert exe is not None
                            rec |= run_pavegrid(
                                exe, data, box, p, args.settle, steps[size], tag, args.final_rebuild
                            )
                        elif code == "liggghts":
                            rec |= run_liggghts(peers, data, box, p, args.settle, steps[size], tag)
                        else:
                            rec |= run_yade(peers, data, box, p, args.settle, steps[size], tag)
                        rec["ok"] = True
                    except (RuntimeError, AttributeError, ValueError, KeyError, OSError) as e:
                        rec |= {"ok": False, "error": str(e)}
                    rec["load_after"] = loadavg()
                    elapsed = time.time() - t0
                    rec["elapsed_s"] = round(elapsed, 3)
                    # CPU time of everything else during the run: the machine's busy ticks minus
                    # what the benchmarked processes used (/usr/bin/time), as CPUs kept busy.
                    if rec.get("cpu_total_s") is not None:
                        busy_s = (cpu_ticks()[0] - ticks0[0]) / os.sysconf("SC_CLK_TCK")
                        rec["others_busy_cpus_during"] = round(
                            max(0.0, busy_s - float(rec["cpu_total_s"])) / elapsed,
                            3,  # type: ignore[arg-type]
                        )
                    results.append(rec)
                    with jsonl.open("a") as fh:
                        fh.write(json.dumps(rec) + "\n")
                    if rec["ok"]:
                        log(
                            f"{tag:<22} {float(rec['pss']):.3e} particle-steps/s  "  # type: ignore[arg-type]
                            f"peak RSS {int(rec['rss_kb']) / 1024:.1f} MB  "  # type: ignore[call-overload]
                            f"Z {float(rec['z_start']):.3f} -> {float(rec['z_end']):.3f}  "  # type: ignore[arg-type]
                            f"load {load[0]:.2f}, busy CPUs before {busy:.2f}, "
                            f"others during {rec.get('others_busy_cpus_during', float('nan')):.2f}"
                        )
                    else:
                        log(f"{tag:<22} FAILED: {rec['error']} (log: benches/peers/logs/{tag}.out)")

    header = machine_header(args, steps)
    pav = next((r for r in results if r["code"] == "pavegrid" and r.get("check")), None)
    notes = [*checks, str(pav["check"])] if pav else checks
    if notes:
        header += ["", "Physics checks:", "", *(f"* {n.removeprefix('CHECK ')}" for n in notes)]
    text = table(results, args.sizes, threads, codes, header)
    (LOGS / "table.md").write_text(text)
    if args.readme:
        readme = ROOT / "benches" / "README.md"
        body = readme.read_text()
        begin, end = "<!-- peer-table:begin -->", "<!-- peer-table:end -->"
        if begin in body and end in body:
            head, rest = body.split(begin, 1)
            readme.write_text(head + begin + "\n" + text + rest[rest.index(end) :])
            log(f"table put into {readme.relative_to(ROOT)}")
        else:
            log(f"{readme}: no {begin} ... {end} markers; README not changed")
    print("\n" + text)
    log(f"table written to {LOGS.relative_to(ROOT) / 'table.md'}; every run in {jsonl.relative_to(ROOT)}")
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
