"""analyse() and run(): the pipeline's numbers, as motionkit run computes them."""

import inspect

import numpy as np
import pandas as pd
import pytest

import motionkit as mk


@pytest.fixture(scope="module")
def study(tmp_path_factory, cli):
    folder = tmp_path_factory.mktemp("reach")
    csv = folder / "reach.csv"
    cli("generate", "reach", "--trials", 3, "--seed", 11, "-o", csv)
    out = folder / "reach.h5"
    cli("run", csv, "-o", out)
    return csv, mk.open_results(out)


def test_analyse_equals_run(study):
    csv, results = study
    summary = results.table("summary/movements")
    for trial in mk.read(csv):
        a = mk.analyse(trial)
        assert isinstance(a.movements, pd.DataFrame) and len(a.movements) >= 1
        stored = results.trial_table(trial, "movements")
        pd.testing.assert_frame_equal(a.movements, stored, check_exact=True)
        for name in ("minjerk", "macc", "invariants"):
            mine, theirs = getattr(a, name), results.trial_table(trial, "fits/" + name if name != "invariants" else name)
            for column in theirs.columns:
                if theirs[column].dtype == np.float64:
                    np.testing.assert_array_equal(mine[column].to_numpy(), theirs[column].to_numpy(), err_msg=f"{name}.{column}")
                else:
                    assert list(mine[column]) == list(theirs[column]), f"{name}.{column}"
        assert a.quality["samples"] == trial.samples
        assert a.smoothed.lambda_mode == "auto"
    assert summary["subject"].map(type).eq(str).all()


def test_analyse_equals_run_on_a_real_recording(tmp_path, cli, datasets):
    # Trials 9 and 18 of rtgData look event-driven on their own; the file as a whole does not,
    # and the commands decide per file (read() records it). Lengths of the segmentation are
    # in metres and converted to the trial's mm.
    from test_smooth import RTG, RTG_FLAGS
    path = f"{datasets}/kinesis_reach_to_grasp/rtgData.txt"
    out = tmp_path / "rtg.h5"
    cli("run", path, *RTG_FLAGS, "-o", out)
    results = mk.open_results(out)
    study = {t.id: t for t in mk.read(path, **RTG)}
    for id in ("0", "9", "18"):
        trial = study[id]
        assert trial.file_sampling == "regular"
        a = mk.analyse(trial)
        for name, relative in (("movements", "movements"), ("minjerk", "fits/minjerk"), ("macc", "fits/macc"),
                               ("invariants", "invariants")):
            pd.testing.assert_frame_equal(getattr(a, name), results.trial_table(trial, relative), check_exact=True,
                                          obj=f"{trial.label} {name}")


def test_analyse_options_and_errors(study):
    csv, _ = study
    trial = mk.read(csv)[0]
    only = mk.analyse(trial, models=["minjerk"], threshold=0.1)
    assert only.macc is None and only.minjerk is not None
    with pytest.raises(mk.OptionError, match="unknown option 'treshold'"):
        mk.analyse(trial, treshold=0.1)
    with pytest.raises(mk.OptionError, match="threshold"):
        mk.analyse(trial, threshold=1.5)
    with pytest.raises(TypeError):
        mk.analyse(trial.positions)
    defaults = mk._motionkit._pipeline_defaults()
    assert defaults["max_cutoff_hz"] == 12.0 and defaults["boundary"] == "free"
    with pytest.raises(mk.OptionError, match="models = 'minjerk': must be of type list"):
        mk.analyse(trial, models="minjerk")
    for key in defaults:
        assert key in inspect.getdoc(mk.analyse), key


def test_run_is_the_command(study, tmp_path, motionkit_binary, monkeypatch):
    csv, results = study
    monkeypatch.setenv("MOTIONKIT_BINARY", motionkit_binary)
    mine = mk.run(csv, tmp_path / "again.h5")
    a, b = mine.table("summary/movements"), results.table("summary/movements")
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    with pytest.raises(mk.InputError, match="threshold"):
        mk.run(csv, tmp_path / "bad.h5", threshold=2)


def test_stages_alone_equal_the_pipeline(study):
    csv, results = study
    trial = mk.read(csv)[1]
    whole = mk.analyse(trial)
    movements = mk.segment(trial)
    pd.testing.assert_frame_equal(movements, whole.movements, check_exact=True)
    assert set(movements.attrs["segmentation"]) >= {"merged", "rejected_short"}
    pd.testing.assert_frame_equal(mk.fit_minimum_jerk(trial), whole.minjerk, check_exact=True)
    pd.testing.assert_frame_equal(mk.fit_macc(trial), whole.macc, check_exact=True)
    pd.testing.assert_frame_equal(mk.fit_submovements(trial), whole.submovements, check_exact=True)
    pd.testing.assert_frame_equal(mk.invariants(trial), whole.invariants, check_exact=True)
    fitted = mk.fit(trial, models=["macc"])
    assert fitted.minjerk is None and fitted.invariants is None and fitted.macc is not None
    with pytest.raises(mk.OptionError, match="until = 'everything'"):
        mk._motionkit._analyse(trial, {}, "everything")


def test_summary_counts_are_integers(study):
    # Every /summary/movements column that comes from an int64 column of a per-trial table is
    # Int64 and holds that column's values, the trial counts too.
    csv, results = study
    summary = results.table("summary/movements")
    trial = mk.read(csv)[0]
    rows = summary[summary["trial"] == trial.id].reset_index(drop=True)
    sources = {"": results.trial_table(trial, "movements"), "minjerk_": results.trial_table(trial, "fits/minjerk"),
               "macc_": results.trial_table(trial, "fits/macc")}
    checked = 0
    for prefix, table in sources.items():
        for column in table.columns:
            name = "movement" if (prefix, column) == ("", "index") else prefix + column
            if table[column].dtype != np.int64 or name not in rows.columns:
                continue
            assert str(rows[name].dtype) == "Int64", name
            assert list(rows[name]) == list(table[column]), name
            checked += 1
    assert checked >= 10
    assert str(summary["submovements_K"].dtype) == "Int64"
    trials = results.table("summary/trials")
    for name in ("failed", "samples", "missing", "segments", "movements"):
        assert str(trials[name].dtype) == "Int64", name
    assert list(trials["samples"]) == [t.samples for t in mk.read(csv)]
    subjects = results.table("summary/subjects")
    assert str(subjects["trials"].dtype) == "Int64" and int(subjects["trials"].sum()) == 3
    assert subjects["median_minjerk_T"].dtype == np.float64


def test_movements_found_elsewhere_are_fitted_as_the_segmentation_s(study):
    # The segmentation's own windows, given back: the same movements (method "given") and the
    # same fits, bit for bit.
    csv, _ = study
    trial = mk.read(csv)[2]
    own = mk.fit(trial, models=["minjerk", "macc"])
    given = mk.fit(trial, movements=own.movements, models=["minjerk", "macc"])
    assert list(given.movements["method"]) == ["given"] * len(own.movements)
    pd.testing.assert_frame_equal(given.movements.drop(columns="method"), own.movements.drop(columns="method"),
                                  check_exact=True)
    pd.testing.assert_frame_equal(given.minjerk, own.minjerk, check_exact=True)
    pd.testing.assert_frame_equal(given.macc, own.macc, check_exact=True)
    # Pairs in any order; a window after the recording is counted, not fitted.
    m = own.movements
    end = float(trial.t[-1])
    pairs = [(end + 1, end + 2)] + list(zip(m["onset_t"], m["offset_t"]))[::-1]
    fits = mk.fit_minimum_jerk(trial, movements=pairs)
    pd.testing.assert_frame_equal(fits, own.minjerk, check_exact=True)
    assert mk.fit(trial, movements=pairs).segmentation["rejected_unsupported"] == 1
    with pytest.raises(mk.OptionError, match="movements: the table has no column offset_t"):
        mk.fit(trial, movements=m.drop(columns="offset_t"))
    with pytest.raises(mk.OptionError, match=r"movements\[0\] = 'ab': must be a pair"):
        mk.fit(trial, movements=["ab"])
    with pytest.raises(mk.OptionError, match=r"windows\[0\] = \[0.5, 0.2\] s: onset and offset"):
        mk.fit(trial, movements=[(0.5, 0.2)])


def test_a_trajectory_smoothed_elsewhere_is_segmented_and_fitted(study):
    # smooth() with the pipeline's movement smoothing (free ends, 12 Hz cap) is the trajectory
    # analyse() makes itself: given, it gives the same movements and fits.
    csv, _ = study
    trial = mk.read(csv)[0]
    own = mk.analyse(trial)
    s = mk.smooth(trial, boundary="free", max_cutoff_hz=12.0)
    given = mk.analyse(trial, smoothed=s)
    assert given.smoothed is None and given.quality["samples"] == trial.samples
    for name in ("movements", "minjerk", "macc"):
        pd.testing.assert_frame_equal(getattr(given, name), getattr(own, name), check_exact=True, obj=name)
    pd.testing.assert_frame_equal(mk.segment(trial, smoothed=s), own.movements, check_exact=True)
    arrays = {"t": s.t, "position": s.position, "velocity": s.velocity, "acceleration": s.acceleration}
    pd.testing.assert_frame_equal(mk.fit_minimum_jerk(trial, smoothed=arrays), own.minjerk, check_exact=True)
    with pytest.raises(mk.InputError, match=rf"smoothed: velocity is 10 × 2; must be {trial.samples} \(the times\) × 2"):
        mk.segment(trial, smoothed=dict(arrays, velocity=s.velocity[:10]))
    with pytest.raises(mk.InputError, match="smoothed: no array 'acceleration'"):
        mk.segment(trial, smoothed={"t": s.t, "position": s.position, "velocity": s.velocity})
    with pytest.raises(mk.OptionError, match="smoothed = list: must be a Smoothed"):
        mk.segment(trial, smoothed=[1, 2])


def test_c3d_analog_channels_and_event_windows(datasets):
    # The KINARM file's EVENTS: STAY_CENTRE at 0 s, TARGET_ON at 1.614 s (docs/formats.md).
    path = f"{datasets}/btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample22/BKINtechnologies.c3d"
    study = mk.read(path, markers=["Right_Hand"], analog="all")
    assert len(study) == 1
    unknown = mk.read(path, markers=["Right_Hand"], analog=["Right_L9Ang"])  # the file fails, as for a marker
    assert len(unknown) == 0
    assert "no analog channel 'Right_L9Ang'; analog channels are: Right_L1Acc" in unknown.failures[0]["message"]
    a = mk.analyse(study[0], segment_method="events:STAY_CENTRE,TARGET_ON")
    assert list(a.movements["method"]) == ["events"]
    assert a.movements["onset_t"][0] == 0.0
    assert abs(a.movements["offset_t"][0] - 1.614) < 1e-6
    with pytest.raises(mk.InputError, match="no event 'TARGET_ON' followed by an event 'STAY_CENTRE'"):
        mk.analyse(study[0], segment_method="events:TARGET_ON,STAY_CENTRE")
    with pytest.raises(mk.OptionError, match="events takes two event labels"):
        mk.analyse(study[0], segment_method="events:TARGET_ON")
