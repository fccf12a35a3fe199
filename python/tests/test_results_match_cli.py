"""The package's results are the command line's: the same files, byte for
byte (by the digests of the result marker), and tables whose columns are
the CSV files' columns with the same numbers."""

import csv

import numpy as np

import gearchaos as gc
from conftest import manifest

SEED = "studies/seed.toml"


def same_as_cli(cli, tmp_path, py_call, *cli_args):
    """Runs the command line into one folder and the package into another,
    and asserts that the two result sets hold the same files."""
    a, b = tmp_path / "cli", tmp_path / "py"
    cli(*cli_args, "--out", a)
    r = py_call(b)
    assert manifest(a) == manifest(b)
    assert r.out == b
    return r, a


def test_simulate(cli, tmp_path):
    st = gc.load(SEED)
    r, a = same_as_cli(cli, tmp_path, lambda o: st.simulate(omega=0.5, out=o, progress=False),
                       "simulate", SEED, "--omega", "0.5")
    with open(a / "poincare.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(r.poincare) == len(rows)
    assert np.array_equal(r.poincare["X"], [float(x["X"]) for x in rows])
    assert list(r.time_history.columns)[:3] == ["tau", "t_s", "X"]
    assert set(r.figures) >= {"time_history", "poincare", "spectrum", "phase_portrait"}


def test_sweep(cli, tmp_path):
    st = gc.load(SEED)
    r, _ = same_as_cli(
        cli, tmp_path,
        lambda o: st.sweep(param="omega", start=0.3, stop=0.7, points=9, direction="both", out=o, progress=False),
        "sweep", SEED, "--param", "omega", "--from", "0.3", "--to", "0.7", "--points", "9", "--direction", "both",
    )
    pts = r.points
    assert len(pts) == 18
    assert sorted(set(pts["direction"])) == ["down", "up"]
    assert np.allclose(sorted(set(pts["value"])), np.linspace(0.3, 0.7, 9))


def test_map(cli, tmp_path):
    st = gc.load(SEED)
    r, _ = same_as_cli(
        cli, tmp_path,
        lambda o: st.map(x=("omega", 0.3, 0.6, 4), y="damping:0.03:0.1:3", out=o, progress=False),
        "map", SEED, "--x", "omega:0.3:0.6:4", "--y", "damping:0.03:0.1:3",
    )
    assert len(r.cells) == 12


def test_continue(cli, tmp_path):
    st = gc.load("studies/seed-continuation.toml")
    r, _ = same_as_cli(
        cli, tmp_path,
        lambda o: st.continue_(start=0.4, stop=0.6, starts=[0.45], max_steps=60, out=o, progress=False),
        "continue", "studies/seed-continuation.toml", "--from", "0.4", "--to", "0.6", "--starts", "0.45",
        "--max-steps", "60",
    )
    b = r.branches
    assert len(b) > 2
    assert isinstance(r.bifurcations, list)


def test_basins(cli, tmp_path):
    st = gc.load(SEED)
    r, _ = same_as_cli(
        cli, tmp_path,
        lambda o: st.basins(omega=0.5, starts=6, neighbours=False, out=o, progress=False),
        "basins", SEED, "--omega", "0.5", "--starts", "6", "--no-neighbours",
    )
    # The six seeded random starts besides the equilibrium and the kicks.
    assert sum(str(s).startswith("random") for s in r.starts["start"]) == 6


def test_frf(cli, tmp_path):
    st = gc.load(SEED)
    r, _ = same_as_cli(
        cli, tmp_path,
        lambda o: st.frf(param="omega", start=0.2, stop=1.2, points=30, out=o, progress=False),
        "frf", SEED, "--param", "omega", "--from", "0.2", "--to", "1.2", "--points", "30",
    )
    assert len(r.frf) == 30
    assert r.modes


def test_a_folder_the_command_line_wrote_reads_back(cli, tmp_path):
    cli("simulate", SEED, "--omega", "0.45", "--out", tmp_path / "s")
    r = gc.read_results(tmp_path / "s")
    assert isinstance(r, gc.SimulateResult)
    assert r.omega == 0.45
    assert r.motion_class == r.summary["class"]


def test_optimise(cli, tmp_path):
    small = {"optimise.speeds": 4, "optimise.window_points": 4, "optimise.map_points": [3, 3],
             "optimise.speed_scan_points": 8}
    st = gc.load("studies/design-seed.toml", set=small)
    sets = [w for ov in st.overrides for w in ("--set", ov)]
    r, _ = same_as_cli(
        cli, tmp_path, lambda o: st.optimise(budget=12, out=o, progress=False),
        "optimise", "studies/design-seed.toml", *sets, "--budget", "12",
    )
    assert len(r.history) == 12
    assert set(r.data) == {"best", "windows"}
    assert r.best


def test_calibrate(cli, tmp_path):
    st = gc.load("studies/seed-calibrate.toml")
    r, _ = same_as_cli(cli, tmp_path, lambda o: st.calibrate(budget=4, out=o, progress=False),
                       "calibrate", "studies/seed-calibrate.toml", "--budget", "4")
    assert set(r.fitted) == {u["key"] for u in r.unknowns}
    assert r.calibrated_study.is_file()
    assert len(r.history) == r.data["calibration"]["evaluations"]
