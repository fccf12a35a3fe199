"""The package's own behaviour: typed results checked against what they
must satisfy, errors with their location and range, threads, progress and
Ctrl-C."""

import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import gearchaos as gc

SEED = "studies/seed.toml"
ROOT = Path(__file__).resolve().parents[2]


def cargo_version():
    for line in (ROOT / "Cargo.toml").read_text().splitlines():
        if line.startswith("version"):
            return line.split('"')[1]


def test_version_is_the_library_version():
    assert gc.__version__ == cargo_version()


def test_commands_are_the_command_line_commands():
    names = {c["name"] for c in gc.commands()}
    assert {"simulate", "sweep", "map", "continue", "basins", "optimise", "runup", "frf", "report"} <= names
    sweep = next(c for c in gc.commands() if c["name"] == "sweep")
    direction = next(a for a in sweep["args"] if a["id"] == "direction")
    assert direction["choices"] == ["up", "down", "both"]


def test_a_period_one_point_has_multipliers_that_give_its_exponent():
    r = gc.load(SEED).simulate(omega=0.5, progress=False)
    assert r.motion_class == "period-1" and r.period == 1
    mu = r.floquet
    assert mu.dtype == np.complex128 and len(mu) == 10
    # Complex multipliers come in conjugate pairs (a real monodromy matrix).
    assert np.allclose(sorted(mu, key=lambda z: (z.real, z.imag)),
                       sorted(mu.conj(), key=lambda z: (z.real, z.imag)))
    # The LLE of a stable periodic orbit is log |mu|max over its period in tau.
    period_tau = 2 * math.pi / r.omega * r.period
    assert r.lle == pytest.approx(math.log(np.abs(mu).max()) / period_tau, rel=1e-9)
    assert r.lle < 0
    # One section point per recorded mesh period, all the same orbit.
    assert np.ptp(r.poincare["X"]) < 1e-9
    # The dynamic factor is the peak contact force of the time history over
    # the static force.
    th = r.time_history
    static = r.summary["static_mesh_force_n"]
    assert r.dynamic_factor == pytest.approx(th["mesh_force_n"].max() / static, rel=1e-3)


def test_overrides_change_the_run_and_are_recorded():
    base = gc.load(SEED)
    damped = base.with_set({"mesh.damping_ratio": 0.1})
    assert damped.overrides == ["mesh.damping_ratio=0.1"]
    a = base.simulate(omega=0.5, progress=False)
    b = damped.simulate(omega=0.5, progress=False)
    assert b.parameters["physical"]["mesh_damping_ratio"] == 0.1
    assert a.parameters["physical"]["mesh_damping_ratio"] == 0.03
    assert b.dynamic_factor != a.dynamic_factor


def test_an_override_out_of_range_names_key_and_range():
    with pytest.raises(gc.StudyError) as e:
        gc.load(SEED, set={"mesh.damping_ratio": -0.5})
    err = e.value
    assert err.key == "mesh.damping_ratio"
    assert err.override == "--set mesh.damping_ratio=-0.5"
    assert err.range and "<=" in err.range
    assert err.exit_code == 2
    assert isinstance(err, ValueError)


def test_a_bad_key_in_a_file_names_file_line_and_key(tmp_path):
    s = tmp_path / "bad.toml"
    s.write_text((ROOT / SEED).read_text().replace("damping_ratio = 0.03", "damping_ratio = -0.2"))
    with pytest.raises(gc.StudyError) as e:
        gc.load(s)
    err = e.value
    assert err.file == str(s)
    assert err.key == "mesh.damping_ratio"
    lines = s.read_text().splitlines()
    assert "damping_ratio = -0.2" in lines[err.line - 1]
    assert err.range
    assert str(s) in str(err)


def test_an_unknown_key_and_a_missing_file_are_study_errors(tmp_path):
    with pytest.raises(gc.StudyError) as e:
        gc.load(SEED, set={"mesh.dampign_ratio": 0.1})
    assert "dampign_ratio" in str(e.value)
    with pytest.raises(gc.StudyError) as e:
        gc.load(tmp_path / "none.toml")
    assert e.value.file == str(tmp_path / "none.toml")


def test_bad_options_are_refused_before_any_run(tmp_path):
    st = gc.load(SEED)
    with pytest.raises(gc.InputError) as e:
        st.sweep(param="omega", start=0.3, stop=0.5, points=3, direction="sideways", out=tmp_path / "x")
    assert "up, down, both" in str(e.value)
    with pytest.raises(TypeError):
        gc.execute("sweep", {"study": SEED, "speed": 3})
    with pytest.raises(gc.InputError) as e:
        st.simulate(omega=0.5, threads=0)
    assert "threads" in str(e.value)
    with pytest.raises(gc.InputError):
        st.basins(omega=0.5, starts=-3)
    assert not (tmp_path / "x").exists()


def test_bools_strings_and_bad_thread_counts_are_refused_in_python_words(tmp_path):
    st = gc.load(SEED)
    sweep = dict(param="omega", start=0.3, stop=0.5, direction="up", init="fresh", out=tmp_path / "x")
    # A bool is an int to Python; as a count it would be a one-point sweep.
    for points in (True, "12", 3.0):
        with pytest.raises(TypeError) as e:
            st.sweep(points=points, **sweep)
        assert "argument `points` takes a whole number (int)" in str(e.value), e.value
    for threads in (-1, 0, 10**30):
        with pytest.raises(gc.InputError) as e:
            st.simulate(omega=0.5, threads=threads)
        assert "threads" in str(e.value) and "1 <= value <= 4096" in str(e.value), e.value
    with pytest.raises(TypeError):
        st.simulate(omega=0.5, threads=True)
    # The command line's option and override names become the keyword
    # arguments the caller wrote.
    with pytest.raises(gc.InputError) as e:
        st.sweep(points=3, **{**sweep, "stop": 0.3})
    assert "argument `stop`" in str(e.value) and "--to" not in str(e.value), e.value
    with pytest.raises(gc.StudyError) as e:
        st.with_set({"mesh.damping_ratio": float("nan")})
    assert "set={'mesh.damping_ratio': nan}" in str(e.value) and "--set" not in str(e.value), e.value
    assert not (tmp_path / "x").exists()


def test_a_str_override_stays_a_string(tmp_path):
    # "123" and "" are strings to Python, so they are to the study: the
    # value reaches the study in TOML quotes.
    st = gc.load(SEED, set={"name": "123", "description": ""})
    assert st.name == "123"
    assert gc.load(SEED, set={"name": 'a "quoted" \\ name'}).name == 'a "quoted" \\ name'
    with pytest.raises(gc.StudyError) as e:
        gc.load(SEED, set={"mesh.damping_ratio": "0.05"})
    assert "expected a number, found the string" in str(e.value), e.value


def test_a_failed_write_is_a_computation_error_and_a_bad_start_an_input_error(tmp_path):
    st = gc.load(SEED)
    with pytest.raises(gc.ComputationError) as e:
        st.simulate(omega=0.5, out="/proc/gearchaos-cannot-write-here", progress=False)
    assert e.value.exit_code == 1 and "/proc" in str(e.value)
    with pytest.raises(gc.StudyError) as e:
        gc.load("studies/seed-continuation.toml").continue_(start=0.4, stop=0.6, starts=[0.7], out=tmp_path / "c")
    assert e.value.key == "continuation.starts" and e.value.range == "0.4 <= value <= 0.6"
    assert not (tmp_path / "c").exists()


def test_results_do_not_depend_on_the_thread_count():
    st = gc.load(SEED)
    runs = [st.sweep(param="omega", start=0.2, stop=0.9, points=12, direction="both",
                     init="fresh", threads=n, progress=False) for n in (1, 2, 3)]
    gc.set_options(tables="numpy")
    try:
        first = runs[0].points
        for r in runs[1:]:
            p = r.points
            for c in first.columns:
                assert np.array_equal(first[c], p[c]) or np.allclose(first[c], p[c], rtol=0, atol=0, equal_nan=True), c
    finally:
        gc.set_options(tables="auto")


def test_progress_reaches_the_callback():
    calls = []
    gc.load(SEED).sweep(param="omega", start=0.3, stop=0.6, points=5, direction="up", init="fresh",
                        progress=lambda d, t, w: calls.append((d, t, w)))
    assert calls
    done, total, _ = calls[-1]
    assert total == 5 and done == 5
    assert [c[0] for c in calls] == sorted(c[0] for c in calls)


def test_an_exception_in_the_callback_stops_the_run_without_a_folder(tmp_path):
    def boom(done, total, stage):
        if done >= 2:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        gc.load(SEED).sweep(param="omega", start=0.1, stop=1.5, points=400, direction="both",
                            init="fresh", progress=boom, out=tmp_path / "s")
    assert not (tmp_path / "s").exists()
    assert not [p for p in tmp_path.iterdir() if ".partial" in p.name]
    # The interrupted state is cleared: the next run writes its results.
    r = gc.load(SEED).simulate(omega=0.5, out=tmp_path / "next", progress=False)
    assert r.motion_class == "period-1"


def test_ctrl_c_stops_a_run_with_keyboard_interrupt_and_no_partial_folder(tmp_path):
    script = textwrap.dedent(f"""
        import os, signal, sys, threading, time
        from pathlib import Path
        import gearchaos as gc
        st = gc.load({SEED!r})
        out = Path(sys.argv[1]) / "sweep"
        # A process started in the background of a non-interactive shell
        # inherits SIGINT ignored, and Python then installs no
        # KeyboardInterrupt handler: install it, as an interactive
        # session has it.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t = time.time()
        try:
            st.sweep(param="omega", start=0.1, stop=1.5, points=int(sys.argv[2]), direction="both",
                     init="fresh", out=out, progress=False)
            print("FINISHED")
        except KeyboardInterrupt as e:
            print("INTERRUPTED", round(time.time() - t, 1), e)
        print("LEFT", sorted(p.name for p in out.parent.iterdir() if p.name.startswith(".sweep.partial") or p.name == "sweep"))
        print("AFTER", st.simulate(omega=0.5, out=out.parent / "after", progress=False).motion_class)
    """)
    # 3000 fresh points both ways take about 20 s on two cores; the
    # interrupt at 1 s must end the call within a few points of work.
    p = subprocess.run([sys.executable, "-c", script, str(tmp_path), "3000"], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    out = p.stdout
    assert p.returncode == 0, p.stderr
    assert "INTERRUPTED" in out, out
    secs = float(out.split("INTERRUPTED", 1)[1].split()[0])
    assert secs < 5, out
    assert "resume=True" in out, out
    assert "LEFT []" in out, out
    assert "AFTER period-1" in out, out
    assert (tmp_path / ".sweep.journal").is_file()


def test_an_interrupted_run_resumes_to_the_same_results(tmp_path):
    script = textwrap.dedent(f"""
        import os, signal, sys, threading
        from pathlib import Path
        import gearchaos as gc
        st = gc.load({SEED!r})
        # A process started in the background of a non-interactive shell
        # inherits SIGINT ignored, and Python then installs no
        # KeyboardInterrupt handler: install it, as an interactive
        # session has it.
        signal.signal(signal.SIGINT, signal.default_int_handler)
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            st.sweep(param="omega", start=0.3, stop=0.6, points=600, direction="both",
                                   init="fresh", out=Path(sys.argv[1]) / "sweep", progress=False)
            print("FINISHED")
        except KeyboardInterrupt:
            print("INTERRUPTED")
    """)
    p = subprocess.run([sys.executable, "-c", script, str(tmp_path)], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert "INTERRUPTED" in p.stdout, p.stdout + p.stderr
    st = gc.load(SEED)
    kw = dict(param="omega", start=0.3, stop=0.6, points=600, direction="both", init="fresh", progress=False)
    resumed = st.sweep(resume=True, out=tmp_path / "sweep", **kw)
    assert any("journal" in line for line in resumed.console.splitlines()), resumed.console
    st.sweep(out=tmp_path / "whole", **kw)
    from conftest import manifest
    assert manifest(tmp_path / "sweep") == manifest(tmp_path / "whole")


def test_the_gil_is_released_while_a_run_computes():
    import threading
    import time
    st = gc.load(SEED)
    done = threading.Event()
    t = threading.Thread(target=lambda: (st.sweep(param="omega", start=0.3, stop=0.6, points=200, direction="both",
                                                  init="fresh", progress=False), done.set()))
    spins = 0
    start = time.perf_counter()
    t.start()
    while not done.is_set() and time.perf_counter() - start < 60:
        spins += 1
    t.join()
    # Holding the GIL the run would leave this thread a few switch intervals
    # (5 ms each); released, the loop turns freely for the whole run.
    elapsed = time.perf_counter() - start
    assert done.is_set()
    assert elapsed > 0.3
    assert spins > 10000 * elapsed


def test_tables_are_numpy_or_pandas_as_chosen():
    r = gc.load(SEED).simulate(omega=0.5, progress=False)
    gc.set_options(tables="numpy")
    try:
        t = r.spectrum
        assert isinstance(t, gc.Table)
        assert t.columns == ["mesh_order", "frequency_hz", "power"]
        assert t["power"].dtype == np.float64
        assert len(t) == len(t["power"])
    finally:
        gc.set_options(tables="auto")
    try:
        import pandas as pd
    except ImportError:
        with pytest.raises(ImportError):
            gc.set_options(tables="pandas")
        assert isinstance(r.spectrum, gc.Table)
    else:
        assert isinstance(r.spectrum, pd.DataFrame)
    with pytest.raises(ValueError):
        gc.set_options(tables="excel")


def test_a_kept_folder_is_replaced_only_when_gearchaos_wrote_it(tmp_path):
    st = gc.load(SEED)
    st.simulate(omega=0.5, out=tmp_path / "r", progress=False)
    st.simulate(omega=0.55, out=tmp_path / "r", progress=False)
    assert gc.read_results(tmp_path / "r").omega == 0.55
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep me")
    with pytest.raises(gc.GearchaosError):
        st.simulate(omega=0.5, out=mine, progress=False)
    assert (mine / "notes.txt").read_text() == "keep me"


def test_runup_and_report(tmp_path):
    st = gc.load("studies/seed-runup.toml")
    r = st.runup(from_rpm=3000, to_rpm=3500, time_s=0.01, out=tmp_path / "suite" / "runup", progress=False)
    ru = r.runup
    assert ru["rpm"][0] == pytest.approx(3000, rel=1e-2)
    assert ru["rpm"].max() == pytest.approx(3500, rel=1e-2)
    assert np.all(np.diff(ru["time_s"]) > 0)
    html = gc.report(tmp_path / "suite")
    assert html.is_file() and "runup" in html.read_text().lower()


def test_run_runs_what_the_study_declares_and_writes_the_report(tmp_path):
    r = gc.load(SEED).run(out=tmp_path / "run", progress=False)
    assert isinstance(r, gc.SimulateResult)
    assert r.report == tmp_path / "run" / "report.html"
    assert "Verdict" in r.report.read_text() or "verdict" in r.report.read_text()


def test_params_are_the_command_lines(cli):
    import json
    assert gc.load(SEED).params() == json.loads(cli("params", SEED, "--json"))


def test_progress_true_draws_a_tqdm_bar_per_stage(monkeypatch):
    import types
    bars = []

    class FakeBar:
        def __init__(self, total, desc, leave):
            self.total, self.desc, self.n, self.closed = total, desc, 0, False
            bars.append(self)

        def refresh(self):
            pass

        def close(self):
            self.closed = True

    auto = types.ModuleType("tqdm.auto")
    auto.tqdm = FakeBar
    monkeypatch.setitem(sys.modules, "tqdm", types.ModuleType("tqdm"))
    monkeypatch.setitem(sys.modules, "tqdm.auto", auto)
    gc.load(SEED).sweep(param="omega", start=0.3, stop=0.6, points=4, direction="up", init="fresh", progress=True)
    assert bars and bars[-1].total == 4 and bars[-1].n == 4
    assert all(b.closed for b in bars)


def test_the_python_example_draws_the_bifurcation_diagram(tmp_path):
    if os.environ.get("GEARCHAOS_PY_FULL") != "1":
        pytest.importorskip("matplotlib", reason="the example needs matplotlib (CI installs it)")
    out = tmp_path / "seed_speed.png"
    p = subprocess.run([sys.executable, "examples/python/seed_speed.py", str(out)], cwd=ROOT,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "282 points" in p.stdout and "chaotic" in p.stdout and "period-1" in p.stdout
