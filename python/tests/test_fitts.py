"""fitts() and fitts_movements(): Fitts' law statistics as motionkit run computes them."""

import numpy as np
import pandas as pd
import pytest

import motionkit as mk


def _summary(path, name):
    import h5py
    with h5py.File(path, "r") as f:
        frame = pd.DataFrame(f["summary/" + name][()])
    for column in frame.columns:
        if frame[column].dtype == object:
            frame[column] = frame[column].str.decode("utf-8")
    return frame


@pytest.fixture(scope="module")
def pointing(tmp_path_factory, cli):
    """Two subjects of generated aimed movements, a sheet with an `instruction` column (the first
    two repetitions of a condition "a", the others "b"), and `motionkit run` over them twice:
    with the defaults and with --by instruction --mt threshold --id nominal --fit-on trials."""
    folder = tmp_path_factory.mktemp("fitts")
    csv = folder / "f.csv"
    cli("generate", "fitts", "-o", csv, "--subjects", 2, "--trials", 4, "--noise-sd", 0.0003, "--seed", 6)
    lines = (folder / "f.trials.csv").read_text().splitlines()
    sheet = folder / "g.trials.csv"
    sheet.write_text("\n".join([lines[0] + ",instruction"] +
                               [line + (",a" if i % 4 < 2 else ",b") for i, line in enumerate(lines[1:])]) + "\n")
    default = folder / "default.h5"
    cli("run", csv, "--trials", sheet, "-o", default)
    grouped = folder / "grouped.h5"
    cli("run", csv, "--trials", sheet, "-o", grouped, "--by", "instruction", "--mt", "threshold", "--id", "nominal",
        "--fit-on", "trials")
    return csv, sheet, default, grouped


def test_fitts_equals_run(pointing):
    csv, sheet, default, _ = pointing
    study = mk.read(csv, trials=sheet)
    assert study.sheet == {"trials_without_row": [], "unused_rows": []}
    assert study[0].metadata["instruction"] in ("a", "b")
    stats = mk.fitts(study)
    pd.testing.assert_frame_equal(stats.fits, _summary(default, "fitts"), check_exact=True)
    pd.testing.assert_frame_equal(stats.conditions, _summary(default, "fitts_conditions"), check_exact=True)
    subjects = _summary(default, "subjects")
    np.testing.assert_array_equal(stats.subjects["We"], subjects["fitts_We"])
    np.testing.assert_array_equal(stats.subjects["throughput"], subjects["fitts_throughput"])
    assert list(stats.subjects["subject"]) == ["S01", "S02"] and stats.failures == []
    # One row per trial, typed: hit as integers, text as str.
    m = stats.movements
    assert len(m) == len(study) and m["hit"].dtype == np.int64 and m["condition"].map(type).eq(str).all()
    assert (m["MT"] > 0).all() and np.isfinite(m["target_x"]).all()


def test_fitts_with_options_equals_run(pointing):
    csv, sheet, _, grouped = pointing
    stats = mk.fitts(mk.read(csv, trials=sheet), by="instruction", mt="threshold", id="nominal", fit_on="trials",
                     threads=2)
    theirs = _summary(grouped, "fitts")
    pd.testing.assert_frame_equal(stats.fits, theirs, check_exact=True)
    assert set(theirs["group"]) == {"a", "b", "all"}
    assert (theirs["mt"] == "threshold: movement offset - onset").all()
    pd.testing.assert_frame_equal(stats.conditions, _summary(grouped, "fitts_conditions"), check_exact=True)


def test_fitts_of_a_movement_table_equals_fitts_of_the_trials(pointing):
    csv, sheet, _, _ = pointing
    study = mk.read(csv, trials=sheet)
    serial = mk.fitts_movements(study, threads=1)
    parallel = mk.fitts_movements(study, threads=2)
    pd.testing.assert_frame_equal(serial, parallel, check_exact=True)
    from_trials = mk.fitts(study)
    from_table = mk.fitts(serial)
    pd.testing.assert_frame_equal(from_table.fits, from_trials.fits, check_exact=True)
    pd.testing.assert_frame_equal(from_table.conditions, from_trials.conditions, check_exact=True)
    # A hand-made table: the statistics need MT and W only (nominal ID without endpoints).
    own = pd.DataFrame({"MT": serial["MT"], "W": serial["W"], "A": serial["A"], "subject": serial["subject"],
                        "condition": serial["condition"]})
    nominal = mk.fitts(own, id="nominal")
    assert len(nominal.subjects) == 2
    laws = nominal.fits["model"].isin(["shannon", "fitts", "sqrt"])
    assert (nominal.fits.loc[laws, "n"] > 0).all()
    assert (nominal.fits.loc[~laws, "n"] == 0).all()  # the Table 1 rules need A2, A3, D3
    assert (nominal.conditions["endpoint"] == "amplitude").all()


def test_fitts_errors_and_skipped_trials(pointing, tmp_path):
    csv, sheet, _, _ = pointing
    study = mk.read(csv, trials=sheet)
    with pytest.raises(mk.OptionError, match=r"mt = 'click': must be fit, threshold or column:NAME"):
        mk.fitts(study, mt="click")
    with pytest.raises(mk.OptionError, match=r"mt-from = 'trial': applies to --mt column:NAME only"):
        mk.fitts_movements(study, mt="threshold", mt_from="trial")
    with pytest.raises(mk.OptionError, match="id"):
        mk.fitts(study, id="both")
    with pytest.raises(TypeError):
        mk.fitts([1, 2, 3])
    # Too few movements for a subject: no statistics, listed as a failure, the others kept.
    few = [t for t in study if t.subject == "S02"][:2] + [t for t in study if t.subject == "S01"]
    stats = mk.fitts(few)
    assert list(stats.subjects["subject"]) == ["S01"]
    assert [(f["subject"], f["stage"]) for f in stats.failures] == [("S02", "fitts")]
    assert "no Fitts statistics" in stats.failures[0]["message"]
    # Trials without a target width are not aimed movements: skipped, as run skips them.
    plain = mk.read(csv)
    movements = mk.fitts_movements(plain[:3])
    assert len(movements) == 0 and movements.attrs["skipped"] == [t.label for t in plain[:3]]
    # A bad width is the trial's failure, named.
    bad = study[0]
    metadata = bad.metadata
    metadata["target_width"] = -1.0
    bad.metadata = metadata
    movements = mk.fitts_movements([bad])
    assert movements.attrs["failures"][0]["stage"] == "fitts"
    assert "target_width = -1: must be a finite width > 0" in movements.attrs["failures"][0]["message"]


def test_read_with_a_sheet_reports_what_did_not_match(pointing, tmp_path):
    csv, sheet, _, _ = pointing
    partial = tmp_path / "partial.csv"
    lines = sheet.read_text().splitlines()
    partial.write_text("\n".join(lines[:3] + ["S09,t001,0.08,A80_W5,0.005,0.08,a"]) + "\n")
    with pytest.warns(UserWarning, match="no row for"):
        study = mk.read(csv, trials=partial)
    assert len(study.sheet["trials_without_row"]) == len(study) - 2
    assert study.sheet["unused_rows"] == [4]
    with pytest.raises(mk.InputError, match="nosuch.csv"):
        mk.read(csv, trials=tmp_path / "nosuch.csv")


def test_empty_text_columns_stay_text(pointing):
    _, _, default, _ = pointing
    failures = mk.open_results(default).table("summary/failures")
    assert len(failures) == 0 and (failures.dtypes == object).all()


def test_fitts_equals_run_on_the_aif_mouse_logs(datasets, cli, tmp_path):
    """Real pointing data (Klar et al. 2025, two participants' logs, 360 trials): the Python
    statistics equal `motionkit run`'s to the last bit, with the click times as MT."""
    import os
    import shutil
    import subprocess
    import sys
    logs = os.path.join(datasets, "aif_pointing_mouse_fitts", "user_data")
    if not os.path.isdir(logs):
        pytest.skip(f"no AIF pointing logs at {logs}")
    chosen = tmp_path / "logs"
    chosen.mkdir()
    for name in sorted(os.listdir(logs)):
        if name.startswith(("P1_", "P2_")):
            shutil.copy(os.path.join(logs, name), chosen / name)
    converter = os.path.join(os.path.dirname(__file__), "..", "..", "datasets", "convert_aif_pointing.py")
    subprocess.run([sys.executable, converter, chosen, tmp_path / "mouse.csv"], check=True, capture_output=True)
    csv, sheet, out = tmp_path / "mouse.csv", tmp_path / "mouse.trials.csv", tmp_path / "mouse.h5"
    cli("run", csv, "--trials", sheet, "--unit", "px", "--mt", "column:hit_t", "-o", out)
    stats = mk.fitts(mk.read(csv, unit="px", trials=sheet), mt="column:hit_t")
    pd.testing.assert_frame_equal(stats.fits, _summary(out, "fitts"), check_exact=True)
    pd.testing.assert_frame_equal(stats.conditions, _summary(out, "fitts_conditions"), check_exact=True)
    assert len(stats.movements) == 360 and stats.failures == []
    shannon = stats.fits[stats.fits["model"] == "shannon"]
    # Mouse pointing: a slope of a few tenths of a second per bit at most, a good fit.
    assert ((shannon["b"] > 0.05) & (shannon["b"] < 0.3) & (shannon["r2"] > 0.8)).all()
