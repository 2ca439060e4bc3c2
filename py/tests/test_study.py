"""pavegrid.study: studies on Dask (a LocalCluster and an external scheduler + workers started here on
localhost), bitwise the same as the serial run; a worker killed mid-case loses only that case; a resumed study
recomputes nothing; bad input (unknown axis key, empty axis, a scheduler that does not answer, a folder of
another study) is a clear error.

The study: the AG material in an 80 x 80 x 160 mm vessel (≈ 160 grains, no grid: a case takes a few
seconds), μ_CA x seeds = 8 cases.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest

import pavegrid.study as st
from pavegrid import ConfigError, FileError

distributed = pytest.importorskip("distributed")

SMALL = """
name = "py-small"
base = "ag"
[set]
"vessel.size" = [0.08, 0.08, 0.16]
"test.strain_rate" = 0.2
"test.cycles" = [{ axial_strain = 1e-3 }]
"""

EIGHT = SMALL + "[axes]\nmu_ca = [0.0, 0.3]\nseed = [1, 2, 3, 4]\n"


def write(tmp: Path, text: str, name: str = "study.toml") -> Path:
    p = tmp / name
    p.write_text(text, encoding="utf-8")
    return p


def results(run: st.StudyRun) -> dict[str, tuple[Any, ...]]:
    """What must be bitwise equal: per case, the porosities and every cycle's figures (not the timings)."""
    out = {}
    for r in run.records:
        assert r["status"] == "done", r
        cyc = tuple(
            (c["resilient_modulus"], c["unloading_tangent"], c["deviator_peak"], c["recoverable_strain"])
            for c in r["cycles"]
        )
        out[r["key"]] = (r["porosity"], r["genesis_porosity"], r["grains"], cyc)
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory: pytest.TempPathFactory) -> st.StudyRun:
    tmp = tmp_path_factory.mktemp("serial")
    return st.run_local(write(tmp, EIGHT), tmp / "out", workers=1)


def test_plan_names_cases_and_rejects_bad_axes(tmp_path: Path) -> None:
    p = st.plan(EIGHT)
    assert len(p["cases"]) == 8
    assert {c["axes"]["seed"] for c in p["cases"]} == {1, 2, 3, 4}
    with pytest.raises(ConfigError, match=r"axes.packing.sead.*unknown key \"sead\""):
        st.plan(SMALL + "[axes]\npacking.sead = [1]\n")
    with pytest.raises(ConfigError, match=r"axes.seed.*at least one value"):
        st.plan(SMALL + "[axes]\nseed = []\n")
    with pytest.raises(ConfigError, match=r"study"):
        st.prepare(str(tmp_path / "no-such-study.toml"))
    assert "table-6-7" in st.SHIPPED and "[axes]" in st.example_toml()


def test_a_folder_of_another_study_is_refused_and_left_alone(tmp_path: Path) -> None:
    st.prepare(write(tmp_path, EIGHT), tmp_path / "out")
    other = write(tmp_path, EIGHT.replace('name = "py-small"', 'name = "other"'), "other.toml")
    with pytest.raises(FileError, match=r'holds the study "py-small"'):
        st.prepare(other, tmp_path / "out")
    assert '"py-small"' in (tmp_path / "out" / "study.json").read_text()


def test_local_cluster_matches_the_serial_run_and_resume_recomputes_nothing(
    tmp_path: Path, serial: st.StudyRun
) -> None:
    assert serial.ran == 8 and serial.done == 8
    seen: list[str] = []
    r = st.run(write(tmp_path, EIGHT), tmp_path / "out", workers=2, progress=lambda rec: seen.append(rec["key"]))
    assert r.ran == 8 and r.skipped == 0 and sorted(seen) == sorted(results(serial))
    assert results(r) == results(serial)
    assert (Path(r.folder) / "index.parquet").exists() and (Path(r.folder) / "index.csv").exists()
    import pyarrow.parquet as pq

    table = pq.read_table(Path(r.folder) / "index.parquet")
    assert table.num_rows == 8 and "mr_1" in table.column_names
    again = st.run(tmp_path / "out", workers=2, progress=False)
    assert again.ran == 0 and again.geneses_ran == 0 and again.skipped == 8
    assert results(again) == results(serial)


def test_a_scheduler_that_does_not_answer_is_a_clear_error_within_seconds(tmp_path: Path) -> None:
    t0 = time.monotonic()
    with pytest.raises(ConfigError, match=r"scheduler = 'tcp://127.0.0.1:9'.*no Dask scheduler answered"):
        st.run(write(tmp_path, EIGHT), tmp_path / "out", scheduler="tcp://127.0.0.1:9", timeout=2)
    assert time.monotonic() - t0 < 15


def _dask(*args: str) -> list[str]:
    exe = shutil.which("dask")
    if exe is not None:
        return [exe, *args]
    return [sys.executable, "-m", "distributed.cli.dask_" + args[0], *args[1:]]


def test_external_scheduler_and_workers_a_killed_worker_loses_only_its_case(
    tmp_path: Path, serial: st.StudyRun
) -> None:
    """A real cluster on localhost: `dask scheduler` and two `dask worker` processes. One worker is killed
    (SIGKILL) while it runs a case; the run goes on (the scheduler may retry the case on the other worker, or
    record it failed); the rerun completes the study; every case equals the serial run's bits."""
    sched_file = tmp_path / "scheduler.json"
    env = dict(os.environ, DASK_DISTRIBUTED__WORKER__DAEMON="False")
    procs: list[subprocess.Popen[bytes]] = []
    log = open(tmp_path / "dask.log", "wb")  # noqa: SIM115 - closed in finally
    try:
        procs.append(
            subprocess.Popen(
                _dask("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                      "--scheduler-file", str(sched_file)),
                stdout=log, stderr=log, env=env,
            )
        )
        for _ in range(100):
            if sched_file.exists() and sched_file.stat().st_size > 0:
                break
            time.sleep(0.1)
        workers = [
            subprocess.Popen(
                _dask("worker", "--scheduler-file", str(sched_file), "--nthreads", "1", "--nworkers", "1",
                      "--no-dashboard", "--name", f"w{i}"),
                stdout=log, stderr=log, env=env,
            )
            for i in range(2)
        ]
        procs += workers
        client = distributed.Client(scheduler_file=str(sched_file), timeout=30)
        client.wait_for_workers(2, timeout=60)
        folder = tmp_path / "out"
        study = write(tmp_path, EIGHT)
        killed: list[int] = []

        def kill_once(rec: dict[str, Any]) -> None:
            # After the first case finishes, kill a worker that is processing another one.
            if killed:
                return
            processing = client.processing()
            for addr, tasks in processing.items():
                if any(str(t).startswith("pavegrid-case-") for t in tasks):
                    pid = client.run(os.getpid, workers=[addr])[addr]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return

        first = st.run(study, folder, client=client, progress=kill_once)
        assert killed, "no worker was processing a case when the first case finished"
        # Only the killed worker's case can be missing or failed; the others are done.
        not_done = [r["key"] for r in first.records if r["status"] != "done"]
        assert len(not_done) <= 1, first.records
        rest = {k: v for k, v in results(serial).items() if k not in not_done}
        assert {r["key"]: v for r in first.records if r["status"] == "done" for v in [results_of(r)]} == rest
        second = st.run(folder, client=client, progress=False)
        assert second.ran == len(not_done)
        assert results(second) == results(serial)
        client.close()
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
        log.close()


def results_of(r: dict[str, Any]) -> tuple[Any, ...]:
    cyc = tuple(
        (c["resilient_modulus"], c["unloading_tangent"], c["deviator_peak"], c["recoverable_strain"])
        for c in r["cycles"]
    )
    return (r["porosity"], r["genesis_porosity"], r["grains"], cyc)


def test_gain_and_fit_from_a_folder(serial: st.StudyRun) -> None:
    # No grid axis: no gain rows, and a fit needs several stress states (one confinement here): none.
    assert st.gain(serial.folder) == []
    assert st.fit(serial.folder) == []
    assert (Path(serial.folder) / "gain.csv").read_text().startswith("cycle,")


GRID_SUCTION = SMALL + """
[axes]
grid = ["none", { preset = "ss20_c5q", cross_elements = [2, 2] }]
mu_ca = [0.0]
seed = [1, 2]
gap = [3e-3]
suction = [1e3, 3e4]
"""


def test_gain_for_a_condition_and_per_season(tmp_path: Path) -> None:
    """A grid x suction study (4 geneses shared by 8 tests): the gain row of one condition, one per season,
    and clear errors naming the argument when none or several rows match."""
    run = st.run_local(write(tmp_path, GRID_SUCTION), tmp_path / "out", workers=2)
    assert all(r["status"] == "done" for r in run.records), run.records
    rows = st.gain(run.folder)
    assert len(rows) == 2
    # Whether each interval is a confidence interval travels with the row (and into gain.csv).
    assert all(isinstance(r["bounded"], bool) and r["nonpositive_resamples"] >= 0 for r in rows)
    assert all(r["bounded"] == (r["nonpositive_resamples"] == 0) for r in rows)
    assert "interval_bounded,nonpositive_resamples" in (Path(run.folder) / "gain.csv").read_text()
    one = st.gain_for(run.folder, {"suction": 1e3})
    assert one["condition"]["suction"] == 1000.0
    assert one == next(r for r in rows if r["condition"]["suction"] == 1000.0)
    assert st.gain_for(run.folder, {"suction": 30000, "gap": 0.003}, cycle=1)["condition"]["suction"] == 3e4
    by_season = st.season_gains(
        run.folder,
        ["summer", "winter", "fall"],
        condition={"suction": 3e4},
        per_season={"summer": {"suction": 1e3}},
    )
    assert list(by_season) == ["summer", "winter", "fall"]
    assert by_season["summer"]["gain"] == one["gain"]
    assert by_season["winter"]["condition"]["suction"] == 3e4 == by_season["fall"]["condition"]["suction"]
    with pytest.raises(ConfigError, match="2 gain rows match") as e:
        st.gain_for(run.folder)
    assert e.value.field == "condition"
    with pytest.raises(ConfigError, match="no gain row"):
        st.gain_for(run.folder, {"suction": 5})
    with pytest.raises(ConfigError, match="winter, fall") as e:
        st.season_gains(run.folder, ["winter", "fall"], per_season={"monsoon": {"suction": 1e3}})
    with pytest.raises(ConfigError, match="cycles 1 to 1"):
        st.gain_for(run.folder, {"suction": 1e3}, cycle=3)
