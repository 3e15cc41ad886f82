"""scripts/run_case.py, as scripts/demo uses it: the CSV and the plot."""

import numpy as np

import run_case


def test_run_case_writes_csv_and_plot(fmu_path, model_description, tmp_path, capsys):
    from fmpy.util import read_csv

    rc = run_case.main(["--case", "2", "--fmu", str(fmu_path), "--out", str(tmp_path)])
    printed = capsys.readouterr().out
    assert rc == 0, printed
    csv_path, png_path = tmp_path / "case2.csv", tmp_path / "case2.png"
    assert str(csv_path) in printed and str(png_path) in printed
    result = read_csv(str(csv_path))
    outputs = [v.name for v in model_description.modelVariables if v.causality == "output"]
    missing = [n for n in outputs if n not in result.dtype.names]
    assert not missing, f"outputs missing from case2.csv: {missing}"
    assert len(result) == 201
    assert np.allclose(result["tibant.excitation"][1:], 1.0)
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png_path.stat().st_size > 10_000
