"""The Python package: runs and sweeps agree with the command line's."""

import json
import os
import subprocess

import numpy as np
import pyarrow.parquet as pq
import pytest

import nhsim

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")
NHSIM = os.environ.get("NHSIM_BIN", os.path.join(ROOT, "target", "debug", "nhsim"))
FAST = {"sim.dt": 0.01}


def cli(*args):
    return subprocess.run([NHSIM, *args], cwd=ROOT, capture_output=True, text=True)


def test_run_returns_numpy_columns_and_the_json_results():
    r = nhsim.run("ch4_smooth", set={"controller.alpha": 2.0, "controller.beta": 1.0}, duration=10.0)
    assert list(r.columns)[:4] == ["t", "x1", "x2", "x3"]
    assert all(isinstance(c, np.ndarray) and c.dtype == np.float64 for c in r.columns.values())
    assert len(r) == 10001 and r.columns["t"][-1] == 10.0
    assert r.results["scenario"] == "smooth_stabiliser"
    assert r.results["steps"] == 10000
    # The same numbers as `nhsim run --json` and `--csv` with the same overrides.
    o = cli("run", "ch4_smooth", "--set", "controller.alpha=2.0", "--set", "controller.beta=1.0",
            "--duration", "10", "--json", "-")
    assert o.returncode == 0, o.stderr
    assert json.loads(o.stdout)["cost"] == r.results["cost"]
    csv = cli("run", "ch4_smooth", "--set", "controller.alpha=2.0", "--set", "controller.beta=1.0",
              "--duration", "10", "--csv", "-").stdout.splitlines()
    last = [float(v) for v in csv[-1].split(",")]
    assert last == [r.columns[name][-1] for name in csv[0].split(",")]


def test_bad_input_raises_value_error_naming_the_argument():
    with pytest.raises(ValueError, match="controller.nope"):
        nhsim.run("ch4_smooth", set={"controller.nope": 1.0})
    with pytest.raises(ValueError, match="START = 1 > STOP = 0"):
        nhsim.sweep("ch4_smooth", vary={"initial_state.1": "1:0:3"})
    with pytest.raises(ValueError, match="no such file"):
        nhsim.run("no_such_scene")
    with pytest.raises(TypeError):
        nhsim.run("ch4_smooth", set={"controller.alpha": object()})


def test_sweep_returns_the_command_lines_rows(tmp_path):
    vary = {"initial_state.1": "-1:1:3", "initial_state.2": "normal(1,0.2)", "controller.u2": ["are", "dre"]}
    t = nhsim.sweep("ch4_smooth", vary=vary, runs=2, seed=3, set=FAST, duration=5)
    assert t.num_rows == 12
    assert t.column_names[:5] == ["run", "initial_state.1", "initial_state.2", "controller.u2", "error"]
    assert str(t.schema.field("run").type) == "uint64"
    assert str(t.schema.field("cost.J").type) == "double"
    assert t.column("controller.u2").to_pylist()[:2] == ["are", "are"]
    # The command line's Parquet of the same sweep holds the same table.
    o = cli("sweep", "ch4_smooth", "--set", "sim.dt=0.01", "--duration", "5.0",
            "--vary", "initial_state.1=-1:1:3", "--vary", "initial_state.2=normal(1,0.2)",
            "--vary", 'controller.u2=["are", "dre"]', "--runs", "2", "--seed", "3", "--out", str(tmp_path / "cli"))
    assert o.returncode == 0, o.stderr
    assert pq.read_table(tmp_path / "cli" / "runs.parquet").equals(t)
    # With out=, the directory is the command line's, byte for byte.
    t2 = nhsim.sweep("ch4_smooth", vary=vary, runs=2, seed=3, set=FAST, duration=5, out=tmp_path / "py")
    assert t2.equals(t)
    for f in ["runs.csv", "runs.parquet", "summary.json", "sweep.json"]:
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / "cli" / f).read_bytes(), f


def test_a_failed_run_is_a_row_and_pandas_works():
    df = nhsim.sweep("ch4_smooth", vary={"controller.beta": [0.5, 2.0]}, set=FAST, duration=5, pandas=True)
    assert len(df) == 2
    assert df["error"].isna()[0] and "beta" in df["error"][1]
    assert np.isnan(df["cost.J"][1]) and df["cost.J"][0] > 0


def test_shipped_scenes_are_listed():
    assert "ch4_smooth" in nhsim.shipped_scenes()
