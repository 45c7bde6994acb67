from __future__ import annotations

import json
import os
import stat

import matplotlib
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import hri_workbench as hw
from hri_workbench import reports


def test_table_is_written_as_csv_json_and_latex(monkeypatch, tmp_path):
    monkeypatch.setenv("HRI_REPORTS_DIR", str(tmp_path))
    monkeypatch.setenv("HRI_PROFILE", "ci")
    hw.reports.set_notebook("99_test")
    df = pd.DataFrame(
        {"mae": [3.66, np.nan], "mark": ["***", ""]},
        index=pd.Index(["BN", "no BN"], name="variant"),
    )
    paths = hw.reports.save_table("table_6_2", df)
    assert {p.parent for p in paths.values()} == {tmp_path / "99_test"}
    data = json.loads(paths["json"].read_text())
    assert data["notebook"] == "99_test" and data["profile"] == "ci"
    assert data["index"] == ["variant"] and data["columns"] == ["mae", "mark"]
    assert data["records"] == [
        {"variant": "BN", "mae": 3.66, "mark": "***"},
        {"variant": "no BN", "mae": None, "mark": ""},
    ]
    assert pd.read_csv(paths["csv"], index_col=0).loc["BN", "mae"] == 3.66
    assert r"\begin{tabular}" in paths["tex"].read_text()


def test_multiindex_columns_are_flattened(tmp_path):
    hw.reports.set_notebook("99_test")
    df = pd.DataFrame(
        [[1, 2]], columns=pd.MultiIndex.from_tuples([("Biwi", "MAE"), ("FLD", "MAE")])
    )
    data = json.loads(hw.reports.save_table("t", df)["json"].read_text())
    assert data["columns"] == ["Biwi / MAE", "FLD / MAE"]
    assert data["records"] == [{"index": 0, "Biwi / MAE": 1, "FLD / MAE": 2}]


def test_custom_latex_is_written_as_given():
    hw.reports.set_notebook("99_test")
    path = hw.reports.save_table("t", pd.DataFrame({"a": [1]}), latex="% mine\n")["tex"]
    assert path.read_text() == "% mine\n"


def test_metrics_accept_numpy_values_and_turn_nan_into_null():
    hw.reports.set_notebook("99_test")
    path = hw.reports.save_metrics(
        "m",
        {
            "mae": np.float32(1.5),
            "n": np.int64(3),
            "curve": np.array([1.0, np.nan]),
            "bad": float("inf"),
        },
    )
    assert json.loads(path.read_text())["metrics"] == {
        "mae": 1.5,
        "n": 3,
        "curve": [1.0, None],
        "bad": None,
    }


def test_figure_is_a_png():
    hw.reports.set_notebook("99_test")
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    path = hw.reports.save_figure("fig", fig)
    plt.close(fig)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_notebook_comes_from_the_environment(monkeypatch):
    monkeypatch.setenv("HRI_NOTEBOOK", "07_from_env")
    assert hw.reports.current_notebook() == "07_from_env"


def test_no_notebook_is_a_clear_error():
    with pytest.raises(RuntimeError, match="set_notebook"):
        hw.reports.save_metrics("m", {})


@pytest.mark.parametrize("name", ["../escape", "a/b", "", ".hidden", "sp ace"])
def test_bad_names_are_refused(name):
    hw.reports.set_notebook("99_test")
    with pytest.raises(ValueError, match="plain file name"):
        hw.reports.save_metrics(name, {})


def test_wrong_types_are_refused():
    hw.reports.set_notebook("99_test")
    with pytest.raises(TypeError, match="DataFrame"):
        hw.reports.save_table("t", {"a": [1]})
    with pytest.raises(TypeError, match="Figure"):
        hw.reports.save_figure("f", "not a figure")
    with pytest.raises(TypeError, match="cannot write"):
        hw.reports.save_metrics("m", {"obj": object()})


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")

    def broken(tmp):
        tmp.write_text("half")
        raise OSError("disk full")

    with pytest.raises(OSError, match="disk full"):
        reports.write_atomic(target, broken)
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def test_written_files_get_the_usual_mode(tmp_path):
    path = reports.write_atomic(tmp_path / "x.txt", lambda tmp: tmp.write_text("x"))
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask


def test_claims_share_one_schema_and_save_as_json(tmp_path, monkeypatch):
    from hri_workbench.reports import Claim, claims_table, save_claims

    monkeypatch.setenv("HRI_REPORTS_DIR", str(tmp_path))
    claims = [
        Claim.versus("DeepGUM beats L2 (Table 5.4)", (7.6, 8.6), (7.61, 8.60)),
        Claim.versus("VisNet beats AudNet", (0.2, 0.3), lower_is_better=False, fmt="{:.3f}"),
        Claim.gain("full beats single on A", 24.66, 18.2),
        Claim.gain("smoothing helps on B", float("nan")),
        Claim("a claim this run cannot test", "74.5", "", None),
    ]
    table = claims_table(claims)
    assert list(table.columns) == ["thesis", "this run", "holds here"]
    assert table.index.name == "claim"
    assert table["holds here"].tolist()[:3] == [True, False, True]
    assert table["holds here"].isna().tolist() == [False, False, False, True, True]
    assert table.loc["DeepGUM beats L2 (Table 5.4)", "this run"] == "7.60 vs 8.60"
    assert table.loc["VisNet beats AudNet", "thesis"] == ""
    assert table.loc["full beats single on A", "thesis"] == "+18.2 points"
    save_claims(claims, notebook="nb")
    records = json.loads((tmp_path / "nb" / "thesis_claims.json").read_text())["records"]
    assert [r["holds here"] for r in records] == [True, False, True, None, None]


def test_claims_table_rejects_repeats_and_other_types():
    from hri_workbench.reports import Claim, claims_table

    one = Claim.gain("x improves", 1.0)
    with pytest.raises(ValueError, match=r"repeated: \['x improves'\]"):
        claims_table([one, one])
    with pytest.raises(TypeError, match=r"claims\[1\] is a dict"):
        claims_table([one, {"claim": "y"}])


def test_rows_this_profile_did_not_run_say_so():
    from hri_workbench.reports import NOT_RUN, mark_not_run

    ours = pd.DataFrame({"mae": [3.1, np.nan, np.nan], "runs": [2, 1, np.nan]}, index=[1, 2, 3])
    thesis = pd.DataFrame({"mae": [3.0, 2.9, 2.8]}, index=[1, 2, 3])
    table = pd.concat({"this run": ours, "thesis": thesis}, axis=1)
    marked = mark_not_run(table, "this run")
    assert marked.loc[3, ("this run", "mae")] == NOT_RUN == marked.loc[3, ("this run", "runs")]
    assert np.isnan(marked.loc[2, ("this run", "mae")])  # a row that ran keeps its own NaN
    assert marked.loc[1, ("this run", "mae")] == 3.1 and marked.loc[3, ("thesis", "mae")] == 2.8
    assert np.isnan(table.loc[3, ("this run", "mae")])  # a copy
    with pytest.raises(ValueError, match="no column group 'ours'"):
        mark_not_run(table, "ours")
