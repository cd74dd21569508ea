"""Tables from the extension module as pandas DataFrames."""

import pandas as pd


def to_frame(table):
    """A DataFrame from {"columns": [...], "data": {...}} (None stays None).

    float64 and int64 columns keep their dtype; text columns are str (object dtype).
    """
    if table is None:
        return None
    return pd.DataFrame({name: table["data"][name] for name in table["columns"]}, columns=table["columns"])
