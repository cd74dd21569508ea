"""Trials from arrays and files, results files, errors."""

import numpy as np
import pandas as pd
import pytest

import motionkit as mk


def test_from_arrays_round_trip_and_views():
    t = np.linspace(0, 1, 101)
    x = np.column_stack([np.sin(t), np.cos(t)])
    trial = mk.from_arrays(t, x, subject="s1", id=3, unit="cm", metadata={"target_width": 2.5, "hand": "left"})
    assert trial.label == "s1/3" and trial.unit == "cm"
    assert trial.samples == 101 and trial.dims == 2
    np.testing.assert_array_equal(trial.t, t)
    np.testing.assert_array_equal(trial.positions, x)
    assert trial.positions.dtype == np.float64 and trial.positions.shape == (101, 2)
    assert trial.metadata == {"target_width": 2.5, "hand": "left"}
    copy = trial.positions
    with pytest.raises(ValueError, match="read-only"):
        copy[0, 0] = 1.0  # a read-only copy: writing into it would change nothing
    trial.positions = 2 * x  # assigning replaces the trial's array; the earlier copy stays valid
    np.testing.assert_array_equal(copy, x)
    np.testing.assert_array_equal(trial.positions, 2 * x)
    np.testing.assert_array_equal(mk.from_arrays(t, np.asfortranarray(x)).positions, x)
    trial.invalid = np.zeros(101)
    with pytest.raises(mk.InputError, match=r"invalid\[0\] = 0.7: flags are 0 or 1"):
        trial.invalid = np.full(101, 0.7)
    one = mk.from_arrays(t, np.sin(t))
    assert one.positions.shape == (101, 1)


def test_trials_pickle_with_every_field(tmp_path):
    import copy
    import pickle
    t = np.linspace(0, 1, 11)
    x = np.column_stack([t, t**2])
    x[4, 0] = np.nan
    trial = mk.from_arrays(t, x, subject="s2", id=7, unit="mm", metadata={"w": 2.0, "hand": "left"},
                           invalid=np.eye(1, 11, 3, dtype=np.uint8)[0])
    trial.file_sampling = "regular"
    trial.channels = {"pressure": {"unit": "device", "values": np.arange(11.0)},
                      "Fz": {"unit": "N", "type": "MISC", "t": np.linspace(0, 1, 41), "values": np.sin(np.arange(41.0))}}
    trial.events = [(0.2, 0.0, "start"), (0.8, 0.1, "Left Foot Strike")]
    for other in (pickle.loads(pickle.dumps(trial)), copy.deepcopy(trial)):
        assert (other.label, other.unit, other.metadata, other.source_file) == (trial.label, "mm", trial.metadata, "<arrays>")
        np.testing.assert_array_equal(other.t, trial.t)
        np.testing.assert_array_equal(other.positions, trial.positions)  # NaN kept
        np.testing.assert_array_equal(other.invalid, trial.invalid)
        assert other.file_sampling == "regular"
        assert set(other.channels) == {"pressure", "Fz"} and other.channels["Fz"]["unit"] == "N"
        assert other.channels["pressure"]["t"] is None
        assert (other.channels["pressure"]["type"], other.channels["Fz"]["type"]) == ("", "MISC")
        np.testing.assert_array_equal(other.channels["Fz"]["t"], trial.channels["Fz"]["t"])
        np.testing.assert_array_equal(other.channels["Fz"]["values"], trial.channels["Fz"]["values"])
        pd.testing.assert_frame_equal(other.events, trial.events)


def test_channels_and_events_are_assigned_and_validated():
    t = np.linspace(0, 1, 21)
    trial = mk.from_arrays(t, np.column_stack([t, -t]), id="a")
    trial.channels = {"pressure": {"unit": "device", "values": np.linspace(0, 1023, 21)}}
    trial.events = pd.DataFrame({"t": [0.25], "duration": [0.5], "label": ["stroke"]})
    assert list(trial.events.dtypes) == [np.float64, np.float64, object]
    assert trial.events["label"].tolist() == ["stroke"] and trial.channels["pressure"]["values"][-1] == 1023
    trial.validate()
    with pytest.raises(mk.InputError, match="channel 'p' has 3 values for 21 sample times"):
        trial.channels = {"p": {"values": np.zeros(3)}}
        trial.validate()


def test_errors_are_python_exceptions_with_the_library_message():
    t = np.linspace(0, 1, 10)
    with pytest.raises(mk.InputError, match="strictly increasing") as e:
        mk.from_arrays(t[::-1], t)
    assert isinstance(e.value, ValueError) and isinstance(e.value, mk.Error)
    with pytest.raises(mk.InputError, match="4 coordinates; must be 1, 2 or 3"):
        mk.from_arrays(t, np.zeros((10, 4)))
    with pytest.raises(mk.InputError, match="3 dimensions"):
        mk.from_arrays(t, np.zeros((10, 1, 1)))
    with pytest.raises(mk.InputError, match="does not exist|no such|not found"):
        mk.read("/nonexistent/file.csv")
    assert issubclass(mk.OptionError, ValueError) and issubclass(mk.IoError, OSError)
    with pytest.raises(mk.OptionError, match="time.unit = 'hours'"):
        mk.read(__file__, time_unit="hours")


def test_read_csv_with_columns_and_failures(tmp_path):
    csv = tmp_path / "pointing.csv"
    rows = ["time,px,py,trial"]
    for trial in (1, 2):
        for i in range(20):
            rows.append(f"{i * 0.01:.2f},{i * trial},{2 * i},{trial}")
    csv.write_text("\n".join(rows) + "\n")
    study = mk.read(csv, columns="t=time,x=px,y=py", unit="mm", subject="p07")
    assert [t.id for t in study] == ["1", "2"] and study.subjects() == ["p07"]
    assert study[1].unit == "mm"
    np.testing.assert_array_equal(study[1].positions[:, 0], np.arange(20) * 2.0)
    same = mk.read(csv, columns={"t": "time", "x": "px", "y": "py"}, unit="mm", subject="p07")
    np.testing.assert_array_equal(same[0].positions, study[0].positions)
    assert study.failures == []
    (tmp_path / "notes.txt").write_text("not a recording\n")
    mixed = mk.read(tmp_path, columns="t=time,x=px,y=py", unit="mm")
    assert len(mixed) == 2 and len(mixed.failures) == 1  # as the commands: the bad file is a failure
    assert "notes.txt" in mixed.failures[0]["source_file"]
    with pytest.raises(mk.OptionError, match="unknown option"):
        mk._motionkit._read([str(csv)], {"colums": "t=time"})


def test_results_file_tables_are_dataframes(tmp_path, cli):
    csv = tmp_path / "reach.csv"
    out = tmp_path / "reach.h5"
    cli("generate", "reach", "--trials", 3, "-o", csv)
    cli("run", csv, "-o", out)
    results = mk.open_results(out)
    assert len(results.trials) == 3
    movements = results.table("summary/movements")
    assert len(movements) >= 3
    assert movements["subject"].map(type).eq(str).all()  # str, not bytes
    assert movements["onset_t"].dtype == np.float64
    trial = results.trials[0]
    assert results.trial_table(trial, "movements")["index"].dtype == np.int64
    k = results.kinematics(trial)
    assert k["velocity"].shape == (trial.samples, trial.dims)
    assert results.trial_table(trial, "fits/minjerk") is not None
    assert results.table("summary/none") is None
    assert results.command_line.startswith("motionkit run")


def test_read_derives_signals_from_marker_columns(tmp_path):
    path = tmp_path / "grasp.csv"
    path.write_text("trial,t,ix,iy,tx,ty\n1,0,3,4,0,0\n1,0.01,6,8,0,0\n1,0.02,,8,0,0\n")
    columns = "t=t,trial=trial,index.x=ix,index.y=iy,thumb.x=tx,thumb.y=ty"
    study = mk.read(path, columns=columns, unit="mm", derive="aperture=distance(index,thumb)")
    assert [t.id for t in study] == ["1_index", "1_thumb", "1_aperture"]
    aperture = study[2]
    assert aperture.dims == 1 and aperture.unit == "mm"
    assert aperture.source_columns == "aperture=distance(index,thumb)"
    np.testing.assert_array_equal(aperture.positions[:2, 0], [5.0, 10.0])
    assert np.isnan(aperture.positions[2, 0])
    only = mk.read(path, columns=columns, derive=["a=distance(index,thumb)", "m=centroid(index,thumb)"],
                   derive_only=True)
    assert [t.id for t in only] == ["1_a", "1_m"]
    np.testing.assert_array_equal(only[1].positions[1], [3.0, 4.0])
    with pytest.raises(mk.OptionError, match=r"derive = 'a=distance\(index\)': distance takes exactly 2 markers"):
        mk.read(path, columns=columns, derive="a=distance(index)")
    # As for any file that cannot be read: listed in the failures, the other files read.
    missing = mk.read(path, columns=columns, derive="a=distance(index,toe)")
    assert len(missing) == 0
    assert "derive a=distance(index,toe): no marker 'toe'; markers are: index, thumb" in missing.failures[0]["message"]


def test_svc_pen_tablet_file_and_its_strokes(tmp_path):
    # Raw convention (device units, ms); the pen is lifted for samples 3 and 4 of 8.
    rows = [(4000 + 40 * i, 7500 + 30 * i * i, 354642400 + 8 * i, 0 if i in (3, 4) else 1, 1190, 720, 9000 + i)
            for i in range(8)]
    path = tmp_path / "pen.svc"
    path.write_text(f"{len(rows)}\n" + "".join(" ".join(map(str, r)) + "\n" for r in rows))
    trial = mk.read(path)[0]
    assert trial.unit == "device" and trial.samples == 8 and trial.dims == 2
    np.testing.assert_allclose(trial.t, [r[2] * 1e-3 for r in rows])
    assert sorted(trial.channels) == ["altitude", "azimuth", "pen_status", "pressure"]
    np.testing.assert_array_equal(trial.channels["pen_status"]["values"], [r[3] for r in rows])
    np.testing.assert_array_equal(trial.channels["pressure"]["values"], [r[6] for r in rows])
    scaled = mk.read(path, scale=200)[0]
    assert scaled.unit == "mm"
    np.testing.assert_allclose(scaled.positions[:, 0], [r[0] / 200 for r in rows])
    # Without segment_method the strokes are the movements: samples 0–2 and 5–7.
    movements = mk.segment(trial)
    assert list(movements["method"]) == ["pen", "pen"]
    np.testing.assert_allclose(movements["onset_t"], [rows[0][2] * 1e-3, rows[5][2] * 1e-3])
    np.testing.assert_allclose(movements["offset_t"], [rows[2][2] * 1e-3, rows[7][2] * 1e-3])
    with pytest.raises(mk.InputError, match="needs a pen_status channel"):
        mk.segment(mk.from_arrays(trial.t, trial.positions), segment_method="pen")
