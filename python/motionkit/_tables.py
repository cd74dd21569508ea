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
