"""Studies (issue 14): Dask rows equal serial rows, a killed worker loses
and duplicates nothing, an interrupted study resumes, every bad input is
refused with its message before anything runs, and runs the FMU refuses or
discards are rows with their message."""

from __future__ import annotations

import copy
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from ankle_study import execute, runner  # noqa: E402
from ankle_study.spec import StudyError  # noqa: E402
from ankle_study.store import read_results  # noqa: E402

# The fixtures are here, not in a conftest.py: tests/python imports its own
# conftest by that name.


@pytest.fixture(scope="session")
def fmu_path() -> Path:
    path = Path(os.environ.get("ANKLE_FMU", ROOT / "target" / "fmu" / "ankle.fmu"))
    if not path.is_file():
        pytest.fail(f"no FMU at {path}: build it with `cargo run -p fmu-pack --release` "
                    "or point ANKLE_FMU at one", pytrace=False)
    return path


@pytest.fixture(scope="session")
def model_description(fmu_path):
    from fmpy import read_model_description

    return read_model_description(str(fmu_path))


def toml_text(d: dict, prefix: str = "") -> str:
    """A small TOML writer for the tests' study dicts (tables, arrays of
    tables, inline tables of scalars)."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, (list, tuple)):
            return "[" + ", ".join(value(x) for x in v) + "]"
        if isinstance(v, dict):
            return "{ " + ", ".join(f'"{k}" = {value(x)}' for k, x in v.items()) + " }"
        return repr(v)

    lines, tables = [], []
    for k, v in d.items():
        if isinstance(v, dict) and not prefix:
            tables.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            tables.append((k, v))
        else:
            lines.append(f'"{k}" = {value(v)}' if "." in k else f"{k} = {value(v)}")
    for k, v in tables:
        if isinstance(v, list):
            for item in v:
                lines.append(f"\n[[{k}]]")
                lines.append(toml_text(item, k))
        else:
            lines.append(f"\n[{k}]")
            lines.append(toml_text(v, k))
    return "\n".join(lines)


@pytest.fixture
def write_study(tmp_path):
    def write(d: dict, name="study.toml") -> Path:
        path = tmp_path / name
        path.write_text(toml_text(d))
        return path

    return write


@pytest.fixture(scope="module")
def client():
    from distributed import Client

    from ankle_study.execute import local_cluster

    with local_cluster(2) as cluster, Client(cluster) as c:
        yield c


BASE = {
    "name": "small",
    "scenario": {"case": 2, "stop_time": 0.05, "step": 1e-3},
    "parameters": {
        "tibant.tendonSlackLength": {"relative": 0.1},
        "tibant.maxIsometricForce": {"relative": 0.1},
        "soleus.optimalFiberLength": {"relative": 0.1},
    },
    "design": {"kind": "lhs", "samples": 24, "seed": 3},
    "record": [
        {"name": "angle", "variable": "ankle.angle"},
        {"name": "peak_tibant", "variable": "tibant.tendonForce", "kind": "max"},
        {"name": "angle_at", "variable": "ankle.angle", "kind": "at", "times": [0.01, 0.03]},
        {"name": "angle_series", "variable": "ankle.angle", "kind": "series", "times": [0.0, 0.02, 0.04]},
    ],
    "execution": {"batch_size": 4},
}


def study(**changes):
    d = copy.deepcopy(BASE)
    for key, value in changes.items():
        section, _, item = key.partition("__")
        if item:
            d[section][item] = value
        else:
            d[section] = value
    return d


def serial_table(write_study, fmu_path, tmp_path, d, name="serial"):
    prep = execute.prepare(write_study(d, f"{name}.toml"), fmu_path)
    execute.run_serial(prep, tmp_path / name, progress=False)
    return read_results(tmp_path / name)


# --- results ----------------------------------------------------------------


def test_nominal_run_matches_fmpy_simulate(write_study, fmu_path, model_description):
    """A run of the study runner (reused instance, FMI called directly) is
    fmpy's simulate_fmu of the same scenario, to the bit."""
    from fmpy import simulate_fmu
    from fmpy.util import read_csv

    d = study(parameters={"tibant.maxIsometricForce": {"values": [905.0, 1000.0]}},
              design={"kind": "grid"}, scenario={"case": 2, "stop_time": 0.2, "step": 1e-3})
    prep = execute.prepare(write_study(d), fmu_path, probe=False)
    with_tmp_fmu(prep)
    rows = runner.run_batch(prep.plan, 0, prep.design)
    assert rows["status"] == ["ok", "ok"]
    for k, f0 in enumerate((905.0, 1000.0)):
        ref = simulate_fmu(str(fmu_path), stop_time=0.2, output_interval=1e-3, relative_tolerance=1e-6,
                           input=read_csv(str(ROOT / "data" / "case2.csv")),
                           start_values={"tibant.maxIsometricForce": f0},
                           output=["ankle.angle", "tibant.tendonForce"], model_description=model_description)
        assert rows["angle"][k] == ref["ankle.angle"][-1]
        assert rows["peak_tibant"][k] == ref["tibant.tendonForce"].max()
        assert rows["angle_at@0.01"][k] == ref["ankle.angle"][10]
    runner.forget_fmu(prep.plan.fmu_sha256)


def with_tmp_fmu(prep, tmp="/tmp"):
    runner.register_fmu(prep.plan.fmu_sha256,
                        runner.extract_fmu_bytes(prep.fmu_bytes, prep.plan.fmu_sha256, tmp))


def test_reused_instance_equals_fresh_instance(write_study, fmu_path):
    """fmi2Reset leaves nothing of the previous run behind (also not of a
    refused one): B after A on one instance equals B on a new instance."""
    d = study(parameters={"soleus.tendonSlackLength": {"range": [0.22, 0.32]}}, design={"kind": "grid"})
    prep = execute.prepare(write_study(d), fmu_path, probe=False)
    with_tmp_fmu(prep)
    plan = prep.plan
    a, refused, b = np.array([0.22]), np.array([0.32]), np.array([0.27])
    reused = runner.Instance(plan, runner._extracted[plan.fmu_sha256])
    assert reused.run(plan, a)[0] == "ok"
    assert reused.run(plan, refused)[0] == "refused"
    after = reused.run(plan, b)
    fresh = runner.Instance(plan, runner._extracted[plan.fmu_sha256]).run(plan, b)
    assert after[0] == "ok" and after == fresh
    runner.forget_fmu(plan.fmu_sha256)


def test_two_workers_give_the_serial_rows(write_study, fmu_path, tmp_path, client):
    d = study()
    expected = serial_table(write_study, fmu_path, tmp_path, d)
    prep = execute.prepare(write_study(d), fmu_path)
    execute.run_dask(prep, tmp_path / "dask", client, progress=False)
    got = read_results(tmp_path / "dask")
    assert got.num_rows == 24 and set(got["status"].to_pylist()) == {"ok"}
    assert got.equals(expected)
    # both workers ran batches (one instance per worker, reused)
    assert len(client.scheduler_info()["workers"]) == 2


def test_killed_worker_loses_and_duplicates_no_row(write_study, fmu_path, tmp_path, client):
    d = study(scenario={"case": 2, "stop_time": 0.2, "step": 1e-3},
              design={"kind": "lhs", "samples": 120, "seed": 5}, execution={"batch_size": 2})
    expected = serial_table(write_study, fmu_path, tmp_path, d)
    prep = execute.prepare(write_study(d), fmu_path)
    out = tmp_path / "killed"
    pids = client.run(os.getpid)
    victim_addr, victim = sorted(pids.items())[0]
    seen = {}

    def kill_mid_study():
        """SIGKILL one worker once 3 of the 60 batches are written: it is
        then running a batch (single-threaded, tasks queued ahead)."""
        try:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline:
                parts = list(out.glob("part-*.parquet")) if out.exists() else []
                if len(parts) >= 3:
                    seen["parts"] = len(parts)
                    os.kill(victim, signal.SIGKILL)
                    return
                time.sleep(0.002)
        except BaseException as e:  # reported by the assertion below
            seen["error"] = repr(e)

    killer = threading.Thread(target=kill_mid_study)
    killer.start()
    execute.run_dask(prep, out, client, progress=False)
    killer.join()
    assert "parts" in seen, f"the worker was not killed during the study: {seen}"
    assert seen["parts"] < 60, "the study had finished before the kill"
    got = read_results(out)
    runs = got["run"].to_numpy()
    assert len(runs) == 120 and len(set(runs)) == 120
    assert got.equals(expected)
    client.wait_for_workers(2, timeout=60)  # the nanny restarted it
    assert victim not in client.run(os.getpid).values()


def test_interrupted_study_resumes_without_redoing(write_study, fmu_path, tmp_path):
    d = study(scenario={"case": 2, "stop_time": 0.2, "step": 1e-3},
              design={"kind": "lhs", "samples": 200, "seed": 7}, execution={"batch_size": 1})
    path = write_study(d)
    out = tmp_path / "interrupted"
    proc = subprocess.Popen([sys.executable, str(ROOT / "scripts" / "study.py"), str(path), "--serial",
                             "--no-progress", "--fmu", str(fmu_path), "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not out.exists() or len(list(out.glob("part-*.parquet"))) < 5):
        time.sleep(0.002)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")}
    assert 5 <= len(before) < 200, f"{len(before)} batches done at the interruption"
    prep = execute.prepare(path, fmu_path)
    execute.run_serial(prep, out, progress=False)
    after = {p.name: p.stat().st_mtime_ns for p in out.glob("part-*.parquet")}
    assert len(after) == 200
    assert all(after[name] == t for name, t in before.items()), "a finished batch was run again"
    expected = serial_table(write_study, fmu_path, tmp_path, d, "reference")
    assert read_results(out).equals(expected)


def test_resume_refuses_a_different_study(write_study, fmu_path, tmp_path):
    serial_table(write_study, fmu_path, tmp_path, study(), "same")
    prep = execute.prepare(write_study(study(design__seed=4), "other.toml"), fmu_path)
    with pytest.raises(StudyError, match="holds the results of a different study"):
        execute.run_serial(prep, tmp_path / "same", progress=False)


# --- bad input: refused before anything runs ---------------------------------


@pytest.mark.parametrize("parameters, message", [
    ({"soleus.maxIsometricForc": {"relative": 0.1}}, "unknown variable 'soleus.maxIsometricForc'"),
    ({"ankle.angle": {"range": [0, 1]}},
     "ankle.angle is not a tunable parameter \\(causality output, variability continuous\\)"),
    ({"muscles.hillBrel": {"range": [1, 2]}},
     "muscles.hillBrel is not a tunable parameter \\(causality calculatedParameter"),
    ({"tibant.excitation": {"range": [0, 1]}}, "tibant.excitation is not a tunable parameter \\(causality input"),
    ({"soleus.initialActivation": {"range": [0.5, 1.5]}},
     "1.5 is outside what the FMU accepts for soleus.initialActivation: \\[0, 1\\]"),
    ({"controlMode": {"values": [1, 3]}}, "3 is not an item of controlMode"),
])
def test_bad_parameter_refused(write_study, fmu_path, parameters, message):
    with pytest.raises(StudyError, match=message):
        execute.prepare(write_study(study(parameters=parameters)), fmu_path)


def test_unknown_recorded_variable_refused(write_study, fmu_path):
    d = study(record=[{"name": "x", "variable": "ankle.angel"}])
    with pytest.raises(StudyError, match="unknown variable 'ankle.angel'"):
        execute.prepare(write_study(d), fmu_path)


def test_design_too_large_for_memory_refused(write_study, fmu_path):
    params = {f"{m}.{p}": {"relative": 0.1} for m in ("soleus", "gasmed", "gaslat", "tibant")
              for p in ("maxIsometricForce", "optimalFiberLength", "tendonSlackLength")}
    d = study(parameters=params, design={"kind": "grid", "levels": 10}, execution={"memory": "1 GiB"})
    with pytest.raises(StudyError, match="the design has 1e\\+12 runs and needs about .* GiB of memory .* "
                                         "more than execution.memory \\(1 GiB\\)"):
        execute.prepare(write_study(d), fmu_path)


def test_centre_refused_by_the_fmu_is_an_error_before_running(write_study, fmu_path):
    d = study(parameters={"soleus.tendonSlackLength": {"range": [0.30, 0.40]}}, design={"kind": "grid"})
    with pytest.raises(StudyError, match="the FMU refuses the centre of the design .*soleus.tendonSlackLength = 0.35 "
                                         "is invalid: must be shorter than the musculotendon length"):
        execute.prepare(write_study(d), fmu_path)


# --- the FMU's refusals and discards: rows with their message ----------------


def test_refused_points_are_rows_with_the_fmus_message(write_study, fmu_path, tmp_path):
    """soleus lts beyond the musculotendon length at 0 deg (0.2914 m) is
    refused at fmi2ExitInitializationMode: those points are rows with status
    'refused' and the FMU's message; the others run."""
    d = study(parameters={"soleus.tendonSlackLength": {"range": [0.22, 0.32]}},
              design={"kind": "grid", "levels": 6})
    prep = execute.prepare(write_study(d), fmu_path)
    assert any("soleus.tendonSlackLength = 0.32" in w and "refused" in w for w in prep.warnings)
    execute.run_serial(prep, tmp_path / "refused", progress=False)
    t = read_results(tmp_path / "refused").to_pandas()
    refused = t[t["status"] == "refused"]
    assert list(refused["soleus.tendonSlackLength"].round(3)) == [0.30, 0.32]
    assert refused["message"].str.contains("fmi2ExitInitializationMode returned error").all()
    assert refused["message"].str.contains("tendonSlackLength").all()
    assert refused["angle"].isna().all()
    assert (t[t["status"] == "ok"]["angle"].notna()).sum() == 4


def test_discarded_run_is_a_failed_row_and_the_study_goes_on(write_study, fmu_path, tmp_path):
    """A foot inertia of 1e-9 kg m^2 makes the integrator give up within
    one 0.2 s communication step (too many steps in one call: fmi2Discard):
    the row says so, the next point runs."""
    d = study(parameters={"foot.inertia": {"values": [1e-9, 0.0147663]}}, design={"kind": "grid"},
              scenario={"case": 2, "stop_time": 0.2, "max_step": 0.2},
              record=[{"name": "angle", "variable": "ankle.angle"}])
    prep = execute.prepare(write_study(d), fmu_path)
    execute.run_serial(prep, tmp_path / "discard", progress=False)
    t = read_results(tmp_path / "discard").to_pandas()
    assert list(t["status"]) == ["discarded", "ok"]
    assert re.search(r"fmi2DoStep\(0, 0.2\) returned discard", t["message"][0])
    assert "integrator failed" in t["message"][0]
    assert np.isnan(t["angle"][0]) and np.isfinite(t["angle"][1])


def test_result_directory_reads_with_pandas(write_study, fmu_path, tmp_path):
    """pandas.read_parquet(out) gives the rows (the manifest is skipped)."""
    import pandas as pd

    table = serial_table(write_study, fmu_path, tmp_path, study(), "pandas")
    df = pd.read_parquet(tmp_path / "pandas").sort_values("run", ignore_index=True)
    assert len(df) == 24 and list(df.columns) == table.column_names
    assert np.array_equal(df["angle"].to_numpy(), table["angle"].to_numpy())


# --- an existing cluster: the FMU and this package travel by themselves -------


def test_existing_scheduler_and_workers_elsewhere(write_study, fmu_path, tmp_path):
    """`dask scheduler` and `dask worker` started in a directory without this
    repository on their path: --scheduler runs the study there, and the rows
    are the serial ones."""
    import json

    d = study()
    expected = serial_table(write_study, fmu_path, tmp_path, d)
    remote = tmp_path / "remote"
    remote.mkdir()
    dask = str(ROOT / ".venv" / "bin" / "dask") if (ROOT / ".venv" / "bin" / "dask").exists() else "dask"
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    scheduler_file = remote / "scheduler.json"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(scheduler_file)], cwd=remote, env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(scheduler_file), "--nworkers", "2",
                                       "--nthreads", "1", "--no-dashboard", "--local-directory", str(remote / "w")],
                                      cwd=remote, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        address = json.loads(scheduler_file.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=60) as c:
            c.wait_for_workers(2, timeout=60)
            assert not any(c.run(lambda: any("ankle_study" in p for p in sys.path)).values())
        out = tmp_path / "remote-out"
        result = subprocess.run([sys.executable, str(ROOT / "scripts" / "study.py"), str(write_study(d)),
                                 "--scheduler", address, "--fmu", str(fmu_path), "--out", str(out),
                                 "--no-progress"], capture_output=True, text=True, timeout=300)
        assert result.returncode == 0, result.stderr
        assert f"on {address} (2 workers)" in result.stdout
        assert read_results(out).equals(expected)
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait(timeout=30)


# --- records and inputs --------------------------------------------------------


def test_rms_against_a_reference_trajectory(write_study, fmu_path, tmp_path):
    """The nominal run's own angle (fmpy, 1 ms steps) as the reference: RMS
    0 for the nominal point, positive for another. (The max record makes
    the study step at 1 ms too: on another grid the angle differs within
    the tolerance.)"""
    from fmpy import simulate_fmu
    from fmpy.util import read_csv

    ref = simulate_fmu(str(fmu_path), stop_time=0.05, output_interval=1e-3, relative_tolerance=1e-6,
                       input=read_csv(str(ROOT / "data" / "case2.csv")), output=["ankle.angle"])
    lines = ["time,ankle.angle"] + [f"{float(t)!r},{float(a)!r}" for t, a in zip(ref["time"][::5], ref["ankle.angle"][::5])]
    (tmp_path / "ref.csv").write_text("\n".join(lines) + "\n")
    d = study(parameters={"tibant.maxIsometricForce": {"values": [905.0, 1000.0]}}, design={"kind": "grid"},
              record=[{"name": "rms", "variable": "ankle.angle", "kind": "rms", "reference": "ref.csv"},
                      {"name": "peak", "variable": "tibant.tendonForce", "kind": "max"}])
    t = serial_table(write_study, fmu_path, tmp_path, d, "rms").to_pandas()
    assert t["rms"][0] == 0.0
    assert t["rms"][1] > 1e-4


def test_ramp_input_needs_no_dense_grid(write_study, fmu_path, tmp_path):
    """A ramp between two input rows is passed as value and derivative, so
    the final angle from communication points at the breakpoints only
    matches the one from 1 ms steps to the integrator's tolerance."""
    (tmp_path / "ramp.csv").write_text(
        "time,tibant.excitation,soleus.excitation\n0,0.1,0.02\n0.1,1,0.02\n0.2,1,0.02\n")
    records = [{"name": "angle", "variable": "ankle.angle"}]
    dense = records + [{"name": "peak", "variable": "tibant.tendonForce", "kind": "max"}]
    base = dict(input="ramp.csv", stop_time=0.2, tolerance=1e-8, max_step=0.2)
    sparse = execute.prepare(write_study(study(scenario=base, record=records), "sparse.toml"), fmu_path)
    assert list(sparse.plan.times) == [0.0, 0.1, 0.2]
    a = serial_table(write_study, fmu_path, tmp_path, study(scenario=base, record=records), "sparse")
    b = serial_table(write_study, fmu_path, tmp_path, study(scenario=base, record=dense), "dense")
    assert np.allclose(a["angle"].to_numpy(), b["angle"].to_numpy(), rtol=1e-5, atol=1e-7)


def test_unknown_key_refused_with_a_suggestion(write_study, fmu_path):
    d = study(scenario={"case": 2, "stop_tme": 0.1})
    with pytest.raises(StudyError, match="scenario: unknown key\\(s\\) \\['stop_tme'\\]"):
        execute.prepare(write_study(d), fmu_path)
    d = study(parameters={"soleus.maxIsometricForc": {"relative": 0.1}})
    with pytest.raises(StudyError, match="did you mean soleus.maxIsometricForce"):
        execute.prepare(write_study(d), fmu_path)


def test_long_steps_are_split_at_max_step(write_study, fmu_path):
    """Only the angle at 0.2 s is recorded: 20 steps of the default 10 ms,
    or 4 of max_step = 0.05, instead of one of 0.2 s."""
    rec = [{"name": "angle", "variable": "ankle.angle"}]
    prep = execute.prepare(write_study(study(record=rec, scenario={"case": 2, "stop_time": 0.2})), fmu_path)
    assert np.allclose(np.diff(prep.plan.times), 0.01) and len(prep.plan.times) == 21
    d = study(record=rec, scenario={"case": 2, "stop_time": 0.2, "max_step": 0.05})
    prep = execute.prepare(write_study(d, "long.toml"), fmu_path)
    assert np.allclose(prep.plan.times, [0, 0.05, 0.1, 0.15, 0.2])


@pytest.mark.parametrize("design, n", [
    ({"kind": "grid", "levels": 4}, 4 ** 3),
    ({"kind": "lhs", "samples": 10, "seed": 2}, 10),
    ({"kind": "montecarlo", "samples": 10, "seed": 2}, 10),
    ({"kind": "saltelli", "samples": 8, "seed": 2}, 8 * (3 + 2)),
])
def test_designs_sized_seeded_and_within_their_ranges(write_study, fmu_path, model_description, design, n):
    from ankle_study.design import build_design, design_size
    from ankle_study.spec import load_study

    st = load_study(write_study(study(design=design)), model_description)
    x = build_design(st)
    assert x.shape == (n, 3) and design_size(st) == n
    assert np.array_equal(x, build_design(st)), "the same seed gives the same design"
    for j, p in enumerate(st.parameters):
        assert p.low <= x[:, j].min() and x[:, j].max() <= p.high
    if design["kind"] != "grid":
        other = load_study(write_study(study(design={**design, "seed": 3}), "other.toml"), model_description)
        assert not np.array_equal(x, build_design(other))


def test_saltelli_power_of_two_and_no_values_outside_grid(write_study, fmu_path):
    with pytest.raises(StudyError, match="power of 2 for saltelli, not 10"):
        execute.prepare(write_study(study(design={"kind": "saltelli", "samples": 10})), fmu_path)
    d = study(parameters={"controlMode": {"values": [1, 2]}}, design={"kind": "lhs", "samples": 4})
    with pytest.raises(StudyError, match="values = \\[...\\] only in a grid design"):
        execute.prepare(write_study(d), fmu_path)


def test_sobol_indices_of_a_known_function_and_failed_blocks():
    """y = x1 + 2 x2 (+ 0 x3) on [0, 1]^3: S1 = ST = 0.2, 0.8, 0. A failed
    run (NaN) removes its whole block of D+2 runs, and is counted."""
    from SALib.sample import sobol as sobol_sample

    from ankle_study.sobol import sobol_indices

    problem = {"num_vars": 3, "names": ["a", "b", "c"], "bounds": [[0, 1]] * 3, "dists": ["unif"] * 3}
    x = sobol_sample.sample(problem, 1024, calc_second_order=False, seed=1)
    y = x[:, 0] + 2 * x[:, 1]
    ind = sobol_indices(problem, y, "y", seed=1)
    assert np.allclose(ind.S1, [0.2, 0.8, 0.0], atol=0.03)
    assert np.allclose(ind.ST, [0.2, 0.8, 0.0], atol=0.03)
    y[7] = np.nan  # in block 1 (rows 5..9)
    ind = sobol_indices(problem, y, "y", seed=1)
    assert (ind.n_base, ind.n_dropped) == (1023, 1)
    assert np.allclose(ind.ST, [0.2, 0.8, 0.0], atol=0.03)
