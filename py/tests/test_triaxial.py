"""pavegrid.triaxial: specimens from Python (presets and specs, errors naming the field, gradations, a small
genesis and test, files, progress, Ctrl-C, the plot)."""

import copy
import doctest
import os
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import pavegrid
import pavegrid.triaxial as tx

# A small AG specimen (about 160 grains instead of 550) with a short test: fast enough for every run.
SMALL = {
    "vessel": {"size": [0.08, 0.08, 0.16]},
    "packing": {"material_pressure": 1e6},
    "test": {"cycles": [{"axial_strain": 0.002}], "strain_rate": 0.2},
}


def small_spec() -> tx.SpecimenSpec:
    return tx.preset("ag").merged(SMALL)


@pytest.fixture(scope="module")
def small():
    """Genesis of the small specimen, with the progress reports it made."""
    seen: list[tuple[str, int, int]] = []
    s = tx.genesis(small_spec(), progress=lambda stage, cycles, limit: seen.append((stage, cycles, limit)))
    return s, seen


@pytest.fixture(scope="module")
def tested(small, tmp_path_factory):
    """The test of a copy of the small specimen (the genesis state kept), written to a file."""
    s, _ = small
    work = s.copy()
    seen: list[tuple[str, int, int]] = []
    out = tmp_path_factory.mktemp("triaxial") / "test.h5"
    r = tx.triaxial_test(work, out, progress=lambda stage, cycles, limit: seen.append((stage, cycles, limit)))
    return r, work, seen


# ------------------------------------------------------------------------------------------- specs


def test_presets_are_listed_and_round_trip():
    names = tx.presets()
    assert {"ag", "ag-ss20", "ag-ss20-wet", "c5n", "c5b", "c5q", "c5q-ss20-moist"} <= set(names)
    assert tuple(names) == tx.PRESETS
    for name in names:
        s = tx.preset(name)
        assert s.name == name
        assert tx.SpecimenSpec.from_dict(s.to_dict()) == s
        assert tx.SpecimenSpec.from_toml(s.to_toml(), name) == s
    ag = tx.preset("ag")
    assert ag["vessel"] == {"shape": "cuboid", "size": [0.12, 0.12, 0.24], "effective_modulus": 500e6}
    assert "grid" not in ag.data
    assert tx.preset("ag-ss20")["grid"] == {"preset": "ss20"}
    assert "moisture" not in ag.data
    assert tx.preset("ag-wet")["moisture"] == {"suction": 20e3, "gap": 3e-3}


def test_spec_from_a_partial_dict_is_completed():
    s = tx.SpecimenSpec.from_dict(
        {
            "vessel": {"shape": "cuboid", "size": [0.1, 0.1, 0.2]},
            "material": {"gradation": {"type": "preset", "name": "c5n"}},
        }
    )
    assert s.name == "specimen"
    assert s["packing"]["seed"] == 10001
    assert s["test"]["confinement"] == 1e6
    assert s["material"]["contact"]["model"] == "hill"


def test_example_toml_parses_as_the_ag_preset(tmp_path):
    assert tx.example_toml() == tx.EXAMPLE_TOML == tx.SpecimenSpec.example_toml()
    assert tx.SpecimenSpec.from_toml(tx.EXAMPLE_TOML) == tx.preset("ag")
    p = tmp_path / "ag.toml"
    p.write_text(tx.preset("c5q-ss20").to_toml(), encoding="utf-8")
    assert tx.SpecimenSpec.load(p) == tx.preset("c5q-ss20")


def test_merged_changes_keys_and_removes_sections():
    s = tx.preset("ag-ss20-wet").merged({"packing": {"seed": 7}}, grid=None, moisture=None, name="x")
    assert s["packing"]["seed"] == 7
    assert s["packing"]["material_pressure"] == 1e6
    assert "grid" not in s.data
    assert "moisture" not in s.data
    assert s.name == "x"
    small = small_spec()
    assert small["vessel"]["size"] == [0.08, 0.08, 0.16]
    assert small["test"]["cycles"] == [{"axial_strain": 0.002}]


def test_bad_input_raises_config_error_naming_the_field():
    with pytest.raises(pavegrid.ConfigError, match=r"test\.confinement") as e:
        tx.preset("ag").merged({"test": {"confinement": -1.0}})
    assert e.value.field == "test.confinement"
    assert isinstance(e.value, ValueError)
    with pytest.raises(pavegrid.ConfigError, match=r"test\.cycles\[0\]\.axial_strain") as e:
        tx.preset("ag").merged({"test": {"cycles": [{"axial_strain": 0.0}]}})
    assert e.value.field == "test.cycles[0].axial_strain"
    with pytest.raises(pavegrid.ConfigError, match="sede"):
        tx.SpecimenSpec.from_dict(tx.preset("ag").to_dict() | {"sede": 3})
    with pytest.raises(pavegrid.ConfigError, match="sede"):
        tx.preset("ag").merged({"packing": {"sede": 3}})
    with pytest.raises(pavegrid.ConfigError, match="c5q-ss20") as e:
        tx.preset("ag2")
    assert e.value.field == "preset"
    with pytest.raises(pavegrid.ConfigError, match=r"packing\.cloud_porosity"):
        tx.preset("ag").merged({"packing": {"cloud_porosity": 1.2}})
    with pytest.raises(pavegrid.ConfigError) as e:
        tx.SpecimenSpec.from_toml("name = 1", "x.toml")
    assert e.value.source == "x.toml"
    with pytest.raises(pavegrid.ConfigError, match="progress"):
        tx.genesis(small_spec(), progress=3)  # type: ignore[arg-type]


# ------------------------------------------------------------------------------------------- gradations


def test_percent_passing_of_c5b_is_table_7():
    assert tx.GRADATION_PRESETS == ("ag", "c5n", "c5b", "c5q")
    assert tx.percent_passing("c5b", 0.019) == pytest.approx(93.0)
    p = tx.percent_passing({"type": "preset", "name": "c5b"}, [0.0048, 0.006, 0.019, 0.023])
    np.testing.assert_allclose(p, [0.0, 39.0, 93.0, 100.0], atol=1e-9)
    assert tx.percent_passing("c5b", np.full((2, 3), 0.023)).shape == (2, 3)
    u = {"type": "uniform", "d_min": 0.014, "d_max": 0.020}
    assert tx.percent_passing(u, 0.014) == 0.0
    assert tx.percent_passing(u, 0.020) == 100.0
    g = tx.gradation("c5b")
    assert g["type"] == "bins"
    assert len(g["bins"]) == 8
    assert g["range"] == pytest.approx((0.0048, 0.023))
    with pytest.raises(pavegrid.ConfigError, match=r"gradation"):
        tx.percent_passing({"type": "uniform", "d_min": -1.0, "d_max": 0.02}, 0.01)
    with pytest.raises(pavegrid.ConfigError, match="c5x"):
        tx.percent_passing("c5x", 0.01)


def test_sample_gradation_is_reproducible_and_fills_the_volume():
    d = tx.sample_gradation("ag", 1e-3, seed=3)
    assert np.array_equal(d, tx.sample_gradation("ag", 1e-3, seed=3))
    assert not np.array_equal(d, tx.sample_gradation("ag", 1e-3, seed=4))
    assert d.min() >= 0.014
    assert d.max() <= 0.020
    assert (np.pi / 6 * d**3).sum() == pytest.approx(1e-3, rel=0.01)
    assert len(tx.sample_gradation("c5b", count=25)) == 25
    with pytest.raises(pavegrid.ConfigError, match="solid_volume"):
        tx.sample_gradation("ag")


# ------------------------------------------------------------------------------------------- genesis and test


def test_small_genesis(small):
    s, _seen = small
    r = s.report
    assert r["grains"] > 0
    assert s.grain_count == r["grains"]
    assert 0.3 < r["porosity"] < 0.5
    assert s.porosity == r["porosity"]
    assert s.name == "ag"
    assert s.spec == small_spec()
    assert not s.has_grid
    x, radii = s.ball_positions(), s.ball_radii()
    assert x.shape == (r["grains"], 3)
    assert radii.shape == (r["grains"],)
    assert np.all(np.abs(x) < [0.05, 0.05, 0.09])
    assert np.all((radii >= 0.007) & (radii <= 0.010))
    assert set(s.ball_groups()) == {"grain"}
    assert [st["step"] for st in r["steps"]] == [3, 4]
    # The report's figures belong to the unchanged preset only: this is "ag" in a smaller vessel.
    assert s.checks() == []
    m = s.model()
    assert isinstance(m, pavegrid.Model)
    assert len(m) == r["grains"]
    assert "Specimen" in repr(s)


def test_genesis_reports_progress(small):
    _, seen = small
    assert seen
    stages = [st for st, _, _ in seen]
    assert all(st.startswith("genesis step") for st in stages)
    assert all(limit == 2_000_000 and 0 <= cycles <= limit for _, cycles, limit in seen)


def test_small_test(tested, small):
    r, work, seen = tested
    assert isinstance(r, tx.TestResult)
    assert len(r.cycles) == 1
    c = r.cycles[0]
    assert c["resilient_modulus"] > 0
    assert c["cycle"] == 1
    assert c["strain_peak"] >= 0.002
    np.testing.assert_array_equal(r.resilient_moduli, [c["resilient_modulus"]])
    assert set(r.samples) == set(tx.SAMPLE_LABELS)
    lengths = {len(v) for v in r.samples.values()}
    assert len(lengths) == 1
    assert lengths.pop() > 10
    assert r.confinement == 1e6
    assert r.strain_rate == 0.2
    assert r.wet_contacts == 0
    assert len(r.initial_dimensions) == 4
    assert r.checks == []  # a changed preset is not compared with the report
    assert seen
    assert any(st.startswith("test cycle 1") for st, _, _ in seen)
    # In place: the worked specimen moved on, the original (copied before) did not.
    s, _ = small
    assert work.model().cycle_count > s.model().cycle_count
    assert work.report == s.report


def test_test_file_is_written_and_loads(tested):
    r, work, _ = tested
    assert r.out is not None
    assert os.path.exists(r.out)
    back = tx.Specimen.load(r.out)
    assert back.report == work.report
    np.testing.assert_array_equal(back.ball_positions(), work.ball_positions())
    h5py = pytest.importorskip("h5py")
    with h5py.File(r.out, "r") as f:
        assert f["samples"].shape == (len(r.samples["time_s"]), len(tx.SAMPLE_LABELS))


def test_snapshots_are_written_and_change_nothing(tested, small, tmp_path):
    r, _, _ = tested
    s, _ = small
    snap = tmp_path / "snap"
    r2 = tx.triaxial_test(s.copy(), snapshots=snap)
    names = sorted(p.name for p in snap.iterdir())
    labels = ["start", "cycle1_peak", "cycle1_end"]
    assert names == sorted(f"{lab}_{kind}.vtp" for lab in labels for kind in ("balls", "contacts"))
    balls = (snap / "start_balls.vtp").read_text()
    assert "<VTKFile" in balls and f'NumberOfPoints="{s.model().ball_count}"' in balls
    # Writing them does not touch the run: the same bits as the test without snapshots.
    np.testing.assert_array_equal(r2.resilient_moduli, r.resilient_moduli)
    np.testing.assert_array_equal(r2.samples["deviator_stress_pa"], r.samples["deviator_stress_pa"])


def test_save_load_round_trip(small, tmp_path):
    s, _ = small
    p = tmp_path / "small.h5"
    s.save(p)
    back = tx.Specimen.load(p)
    assert back.report == s.report
    assert back.spec == s.spec
    np.testing.assert_array_equal(back.ball_positions(), s.ball_positions())
    np.testing.assert_array_equal(back.ball_radii(), s.ball_radii())
    with pytest.raises(pavegrid.FileError):
        tx.Specimen.load(tmp_path / "missing.h5")


def test_copy_is_independent(small):
    s, _ = small
    for c in (s.copy(), copy.copy(s), copy.deepcopy(s)):
        assert c is not s
        assert c.native is not s.native
        assert c.report == s.report


def test_an_exception_in_the_progress_callback_stops_genesis():
    calls = []

    def fail(stage: str, cycles: int, limit: int) -> None:
        calls.append(stage)
        raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        tx.genesis(small_spec(), progress=fail)
    assert len(calls) == 1


def test_a_genesis_that_cannot_converge_is_a_simulation_error():
    spec = small_spec().merged({"packing": {"max_cycles": 200}})
    with pytest.raises(pavegrid.SimulationError, match=r"packing\.max_cycles") as e:
        tx.genesis(spec)
    assert e.value.test == "genesis"
    assert e.value.limit_field == "packing.max_cycles"
    assert e.value.limit == 200
    assert e.value.stage.startswith("genesis step")
    assert isinstance(e.value.model, pavegrid.Model)
    assert len(e.value.model) > 0


def test_a_load_the_specimen_cannot_carry_fails_at_the_strain_limit():
    spec = small_spec().merged(
        {"test": {"cycles": [{"deviator_max": 50e6}], "max_axial_strain": 2e-3}}
    )
    specimen = tx.genesis(spec)
    with pytest.raises(pavegrid.SimulationError, match="the specimen failed") as e:
        tx.triaxial_test(specimen)
    assert e.value.test == "triaxial"
    assert e.value.stage == "test cycle 1 loading"
    assert e.value.limit_field == "test.max_axial_strain"
    assert e.value.limit == 2e-3
    # A strain target at or above the limit is refused before anything runs.
    with pytest.raises(pavegrid.ConfigError, match=r"test\.cycles\[0\]\.axial_strain"):
        tx.genesis(small_spec().merged({"test": {"max_axial_strain": 1e-3}}))


@pytest.mark.skipif(not hasattr(signal, "pthread_kill"), reason="needs POSIX signals")
def test_ctrl_c_stops_genesis_with_keyboard_interrupt(sigint_raises: None):
    started = threading.Event()
    seen: list[int] = []

    def interrupt() -> None:
        started.wait()
        os.kill(os.getpid(), signal.SIGINT)

    def progress(stage: str, cycles: int, limit: int) -> None:
        seen.append(cycles)
        started.set()

    t = threading.Thread(target=interrupt)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            tx.genesis("ag", progress=progress)  # the full AG specimen: far longer than the interrupt
    finally:
        started.set()
        t.join()
    assert seen


# ------------------------------------------------------------------------------------------- docs and imports


def test_module_docstring_examples():
    result = doctest.testmod(tx, raise_on_error=False, verbose=False)
    assert result.attempted > 0
    assert result.failed == 0


def test_import_does_not_need_matplotlib():
    code = "import sys, pavegrid.triaxial; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=60)
    assert out.stdout.strip() == "False"


def test_public_names():
    for name in tx.__all__:
        assert hasattr(tx, name), name
    assert pavegrid.triaxial is tx
    for name in ("Specimen", "triaxial_genesis", "triaxial_test", "triaxial_percent_passing"):
        assert hasattr(pavegrid._core, name), name


# ------------------------------------------------------------------------------------------- plots


@pytest.fixture
def agg():
    mpl = pytest.importorskip(
        "matplotlib", reason="matplotlib is not installed (pip install 'pavegrid[plot]')"
    )
    mpl.use("Agg")
    import matplotlib.pyplot as plt

    yield plt
    plt.close("all")


def test_plot_renders(agg, tested):
    r, _, _ = tested
    ax = r.plot()
    ax.figure.canvas.draw()
    curve = ax.get_lines()[0]
    np.testing.assert_allclose(curve.get_xdata(), r.samples["axial_strain"] * 100)
    np.testing.assert_allclose(curve.get_ydata(), r.samples["deviator_stress_pa"] / 1e3)
    assert ax.get_xlabel() == "axial strain (%)"
    assert ax.get_ylabel() == "deviator stress (kPa)"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("M_r" in t and "MPa" in t for t in labels), labels
    _, ax2 = agg.subplots()
    assert r.plot(ax=ax2, moduli=False) is ax2
    assert len(ax2.get_lines()) == 1
