"""Gain-factor studies: many specimens from one study file, run on a Dask cluster or on local threads.

A study file (TOML; :func:`example_toml` prints one) names a base specimen and axes to vary (grid on/off,
μ_CA, seeds, suction, gap, confinement, any key path of a specimen file). It expands into cases, each one
genesis + triaxial test keyed by a hash of its full inputs and written to its own file in the study folder;
cases that differ only in moisture and test share one genesis. The folder is resumable: a rerun skips
finished cases and reruns failed or interrupted ones.

>>> import pavegrid.study as st
>>> plan = st.plan(st.shipped_toml("example"))
>>> len(plan["cases"]), sorted(plan["cases"][0]["axes"])
(8, ['grid', 'mu_ca', 'seed'])

:func:`run` submits the cases to Dask — a ``LocalCluster`` by default (one worker process per core, one
thread per worker, the engine releasing the GIL), a running scheduler by address
(``scheduler="tcp://host:8786"``) or any ``distributed.Client`` (for example one of a ``dask-jobqueue``
``SLURMCluster``, see ``py/README.md``). Workers must see the study folder (a shared file system on a
cluster). Results stream back as cases finish; a case that fails is recorded with its error and the others go
on; Ctrl-C cancels what is left, keeps what finished and re-raises ``KeyboardInterrupt``. :func:`run_local`
runs the same folder on local threads without Dask (the CLI's ``pavegrid study run``); both give the same
bits for every case.

From a folder: :func:`index` (one row per case; also written as ``index.csv``, ``index.json`` and, with
pyarrow, ``index.parquet``), :func:`gain` (gain factors at matched porosity with bootstrap intervals) and
:func:`fit` (the MEPDG universal and k-θ models). Dask and pyarrow come with ``pip install "pavegrid[study]"``.
"""

from __future__ import annotations

import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from pavegrid import _core
from pavegrid._core import ConfigError

__all__ = [
    "SHIPPED",
    "StudyRun",
    "example_toml",
    "fit",
    "gain",
    "gain_for",
    "index",
    "plan",
    "prepare",
    "run",
    "run_local",
    "season_gains",
    "shipped_toml",
]

#: The names of the studies shipped with pavegrid (``example``, ``demo``, ``table-6-7``, …).
SHIPPED: tuple[str, ...] = tuple(_core.study_shipped())

Record = dict[str, Any]


def shipped_toml(name: str) -> str:
    """The text of a shipped study (see :data:`SHIPPED`)."""
    return _core.study_shipped_toml(name)


def example_toml() -> str:
    """A complete, commented example study file."""
    return shipped_toml("example")


def plan(text: str, dir: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """Expands a study file's text into its cases (``key``, ``genesis_key``, ``axes``) without touching any
    folder; ``dir`` is where its ``base_file`` lives. Raises :class:`ConfigError` naming the axis."""
    return _core.study_plan(text, None if dir is None else os.fspath(dir))


def prepare(study: str | os.PathLike[str], out: str | os.PathLike[str] | None = None) -> dict[str, Any]:
    """Plans ``study`` (a study file, a study folder or a shipped name) and prepares its folder (``out``,
    default ``pavegrid-out/study/<name>``). Returns ``name``, ``folder``, ``cases``, ``geneses``, ``gain``
    (the study's gain settings) and ``axes``. A folder of another study raises :class:`FileError`."""
    return _core.study_prepare(os.fspath(study), None if out is None else os.fspath(out))


@dataclass
class StudyRun:
    """What :func:`run` did: the records of every case (``status`` ``done``, ``failed`` or ``pending``), how
    many geneses and cases ran now, how many cases were done before, and the folder."""

    folder: str
    records: list[Record]
    ran: int
    geneses_ran: int
    skipped: int
    failed: list[str] = field(default_factory=list)

    @property
    def done(self) -> int:
        """Cases done (now or before)."""
        return sum(r["status"] == "done" for r in self.records)


# The functions the workers run (module level, so Dask pickles them by reference).
def _genesis_task(folder: str, key: str, threads: int) -> Record:
    rec: Record = _core.study_run_genesis(folder, key, threads)
    return rec


def _case_task(folder: str, key: str, threads: int, _genesis: Any = None) -> Record:
    rec: Record = _core.study_run_case(folder, key, threads)
    return rec


def _say(progress: bool | Callable[[Record], None], rec: Record, k: int, n: int) -> None:
    if callable(progress):
        progress(rec)
    elif progress:
        if rec["status"] == "done":
            mr = " / ".join(f"{c['resilient_modulus'] / 1e6:.1f}" for c in rec["cycles"])
            what = f"porosity {rec['porosity']:.4f}, M_r {mr} MPa"
        else:
            what = f"FAILED: {rec.get('error')}"
        axes = " ".join(f"{a}={v}" for a, v in rec["axes"].items())
        print(f"[{k}/{n}] {rec['key']} {axes}: {what}", file=sys.stderr, flush=True)


def _client(
    client: Any, scheduler: str | None, workers: int | None, timeout: float
) -> tuple[Any, Callable[[], None]]:
    """The client to use and how to close what was opened here."""
    try:
        from distributed import Client, LocalCluster
    except ImportError as e:  # pragma: no cover - the extra is installed in the tests
        raise ImportError('pavegrid.study.run needs Dask: pip install "pavegrid[study]"') from e
    if client is not None:
        if scheduler is not None:
            raise ConfigError("scheduler: give either client or scheduler, not both")
        return client, lambda: None
    if scheduler is not None:
        t0 = time.monotonic()
        try:
            c = Client(scheduler, timeout=timeout)
        except (OSError, TimeoutError) as e:
            raise ConfigError(
                f"scheduler = {scheduler!r}: no Dask scheduler answered within {timeout:g} s "
                f"({time.monotonic() - t0:.1f} s; {type(e).__name__}: {e}); start one with "
                "`dask scheduler` or leave scheduler out for a LocalCluster"
            ) from None
        return c, c.close
    n = workers or os.cpu_count() or 1
    cluster = LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None
    )
    c = Client(cluster)

    def close() -> None:
        c.close()
        cluster.close()

    return c, close


def _finish(folder: str) -> list[Record]:
    records: list[Record] = _core.study_write_index(folder)
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return records
    pq.write_table(pa.Table.from_pylist([_flat(r) for r in records]), os.path.join(folder, "index.parquet"))
    return records


def _flat(r: Mapping[str, Any]) -> dict[str, Any]:
    """A record as one flat row (axes as ``axis.<key>`` text, per-cycle moduli as ``mr_<k>``)."""
    row: dict[str, Any] = {
        k: v for k, v in r.items() if k not in ("axes", "cycles")
    }
    for k, v in r["axes"].items():
        row[f"axis.{k}"] = v if isinstance(v, str) else repr(v)
    for i, c in enumerate(r["cycles"], 1):
        row[f"mr_{i}"] = c["resilient_modulus"]
        row[f"tangent_{i}"] = c["unloading_tangent"]
    return row


def run(
    study: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    client: Any = None,
    scheduler: str | None = None,
    workers: int | None = None,
    threads_per_case: int = 1,
    progress: bool | Callable[[Record], None] = True,
    timeout: float = 5.0,
) -> StudyRun:
    """Runs the unfinished geneses and cases of ``study`` (a study file, folder or shipped name) on Dask.

    ``client``: a ``distributed.Client`` to use; ``scheduler``: the address of a running scheduler
    (``tcp://host:8786``; one that does not answer within ``timeout`` seconds raises :class:`ConfigError`);
    neither: a ``LocalCluster`` of ``workers`` processes (default: the cores), closed at the end.
    ``progress``: print a line per finished case to standard error (``True``), nothing (``False``), or call
    ``progress(record)``. A case whose task dies (its worker lost more often than the scheduler allows) is
    recorded as failed with the error; the others go on. Ctrl-C cancels what is left and re-raises.
    """
    info = prepare(study, out)
    folder: str = info["folder"]
    geneses, cases = _core.study_pending(folder)
    skipped = len(info["cases"]) - len(cases)
    c, close = _client(client, scheduler, workers, timeout)
    failed: list[str] = []
    ran = 0
    futures: list[Any] = []
    try:
        from distributed import as_completed

        by_genesis = {
            g: c.submit(_genesis_task, folder, g, threads_per_case, key=f"pavegrid-genesis-{g}", pure=False)
            for g in geneses
        }
        genesis_of = {x["key"]: x["genesis_key"] for x in info["cases"]}
        case_futures = {
            c.submit(
                _case_task,
                folder,
                k,
                threads_per_case,
                by_genesis.get(genesis_of[k]),
                key=f"pavegrid-case-{k}",
                pure=False,
            ): k
            for k in cases
        }
        futures = list(by_genesis.values()) + list(case_futures)
        for fut in as_completed(list(case_futures)):
            k = case_futures[fut]
            try:
                rec = fut.result()
            except Exception as e:  # a task that died outside the case: record it, go on
                rec = _core.study_record_failure(folder, k, f"{type(e).__name__}: {e}")
            ran += 1
            if rec["status"] != "done":
                failed.append(k)
            _say(progress, rec, ran, len(cases))
    except KeyboardInterrupt:
        c.cancel(futures)
        _finish(folder)
        raise
    finally:
        close()
    records = _finish(folder)
    return StudyRun(
        folder=folder,
        records=records,
        ran=ran,
        geneses_ran=len(geneses),
        skipped=skipped,
        failed=failed,
    )


def run_local(
    study: str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    *,
    workers: int | None = None,
    threads_per_case: int = 1,
) -> StudyRun:
    """Runs the unfinished cases of ``study`` on local threads in this process (no Dask; the CLI's runner).
    Ctrl-C stops it with ``KeyboardInterrupt``; finished cases are kept."""
    info = prepare(study, out)
    folder: str = info["folder"]
    geneses, cases = _core.study_pending(folder)
    _core.study_run_local(folder, workers, threads_per_case)
    records = _finish(folder)
    return StudyRun(
        folder=folder,
        records=records,
        ran=len(cases),
        geneses_ran=len(geneses),
        skipped=len(info["cases"]) - len(cases),
        failed=[r["key"] for r in records if r["status"] == "failed"],
    )


def index(folder: str | os.PathLike[str]) -> list[Record]:
    """The records of a study folder, one per case of its plan (also written as index.csv / .json /
    .parquet)."""
    return _finish(os.fspath(folder))


def gain(folder: str | os.PathLike[str]) -> list[Record]:
    """Gain factors at matched porosity, per condition and cycle, with bootstrap intervals (also written to
    ``gain.csv`` and ``gain.json``). Each row: ``condition``, ``cycle``, ``target``, ``porosity`` (n*),
    ``matched``, ``common_range``, ``mr_grid``, ``mr_no_grid``, ``gain``, ``gain_over_range``, ``interval``,
    ``bounded`` (False when in ``nonpositive_resamples`` of the resamples a refitted curve's M_r at n* was not
    positive: the ratio passed through a pole and ``interval`` is not a confidence interval), ``confidence``,
    ``resamples`` and the two fitted curves ``grid`` / ``no_grid``."""
    rows: list[Record] = _core.study_gain(os.fspath(folder))
    return rows


def fit(folder: str | os.PathLike[str]) -> list[Record]:
    """The MEPDG universal and k-θ models fitted per side (grid / no grid) to a study folder's moduli (also
    written to ``fit.json``): ``grid``, ``fit`` (``model``, ``k1``, ``k2``, ``k3``, ``r_squared``,
    ``points``) and ``points`` (σ3, q, DEM M_r, fitted M_r)."""
    rows: list[Record] = _core.study_fit(os.fspath(folder))
    return rows


def gain_for(
    folder: str | os.PathLike[str], condition: Mapping[str, Any] | None = None, cycle: int | None = None
) -> Record:
    """The one gain row (as :func:`gain` gives them) at ``cycle`` (default: the last) whose condition matches
    ``condition`` (``{axis: value}``: a number matches by value, a string or a grid table as the rows show it;
    axes left out match any value). Raises :class:`pavegrid.ConfigError` naming ``condition`` and listing the
    rows when none or several match — the same choice as ``pavegrid design --gain-from FOLDER --condition``."""
    row: Record = _core.study_gain_for(os.fspath(folder), dict(condition or {}), cycle)
    return row


def season_gains(
    folder: str | os.PathLike[str],
    seasons: Sequence[str],
    condition: Mapping[str, Any] | None = None,
    per_season: Mapping[str, Mapping[str, Any]] | None = None,
    cycle: int | None = None,
) -> dict[str, Record]:
    """One gain row per season of a design, keyed by season name: each season takes ``condition`` with the
    keys of its entry in ``per_season`` replacing them (suction varying with the season, say) — the same
    choice as ``pavegrid design --gain-from FOLDER --season-condition SEASON:key=value``. Put each row's
    ``gain`` into the season's ``gain_factor`` of a design to evaluate it with the gains::

        rows = study.season_gains(folder, [s["name"] for s in seasons],
                                  per_season={"summer": {"suction": 5e3}, "winter": {"suction": 60e3}},
                                  condition={"suction": 30e3})
        seasons = [dict(s, gain_factor=rows[s["name"]]["gain"]) for s in seasons]
    """
    names = list(seasons)
    per = {k: dict(v) for k, v in (per_season or {}).items()}
    rows: list[Record] = _core.study_season_gains(os.fspath(folder), names, dict(condition or {}), per, cycle)
    return dict(zip(names, rows, strict=True))
