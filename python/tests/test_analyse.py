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
