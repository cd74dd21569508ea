"""Tables from the extension module as pandas DataFrames."""

import pandas as pd


def to_frame(table):
    """A DataFrame from {"columns": [...], "data": {...}} (None stays None).

    float64 and int64 columns keep their dtype; text columns are str (object dtype).
    """
    if table is None:
        return None
    data = {}
    for name in table["columns"]:
        value = table["data"][name]
        # Text arrives as a list: object dtype even when empty (pandas would make that float64).
        data[name] = pd.Series(value, dtype=object) if isinstance(value, list) else value
    return pd.DataFrame(data, columns=table["columns"])


# The count and flag columns of the /summary tables. The file stores every number of these
# tables as float64 (NaN where a trial lacks a cell: docs/hdf5-schema.md); here they are
# pandas' nullable integers (Int64, <NA> for NaN), as the per-trial tables' int64 columns.
_SUMMARY_INTEGERS = {
    "summary/movements": {
        "movement", "truncated", "minjerk_converged", "minjerk_valid", "minjerk_iterations", "minjerk_samples",
        "macc_outlier", "macc_lower_limit_feasible", "macc_converged", "macc_valid", "macc_iterations",
        "macc_samples", "submovements_K", "submovements_valid",
    },
    "summary/trials": {
        "failed", "samples", "missing", "invalid", "held", "spikes", "jumps", "events", "bridged", "unsupported",
        "segments", "movements",
    },
    "summary/subjects": {
        "trials", "failed_trials", "movements", "invalid_minjerk_fits", "invalid_macc_fits",
        "invalid_submovements_fits",
    },
}


def summary_integers(path, frame):
    """`frame` (the table at `path`) with its /summary count columns as Int64. A column holding
    a value that is not a whole number keeps float64 (it is not the count the schema names)."""
    if frame is None:
        return None
    for name in _SUMMARY_INTEGERS.get(path.strip("/"), ()):
        if name not in frame.columns or frame[name].dtype.kind != "f":
            continue
        values = frame[name]
        present = values.dropna()
        if ((present == present.round()) & (present.abs() < 2**53)).all():
            frame[name] = values.astype("Int64")
    return frame
