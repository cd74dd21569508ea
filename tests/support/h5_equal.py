#!/usr/bin/python3
"""Exit 0 when two motionkit results files hold the same groups, datasets and attributes
(types and shapes equal, numbers equal to the last bit: NaN to the same NaN, -0 only to -0),
else print the first difference and exit 1. The root attributes that say when and how a file
was made (created, command_line) are not compared, nor those named by --ignore.

usage: h5_equal.py [--ignore ROOT_ATTRIBUTE]... A.h5 B.h5
"""
import sys

import h5py
import numpy as np

IGNORED_ROOT_ATTRIBUTES = {"created", "command_line"}


def same_values(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.names:
        return all(same_values(a[name], b[name]) for name in a.dtype.names)
    if a.dtype.kind in "fiub":
        return np.ascontiguousarray(a).tobytes() == np.ascontiguousarray(b).tobytes()
    return bool(np.array_equal(a, b))


def compare(a, b, path):
    ignored = IGNORED_ROOT_ATTRIBUTES if path == "/" else set()
    keys_a = set(a.attrs) - ignored
    keys_b = set(b.attrs) - ignored
    if keys_a != keys_b:
        return f"{path}: attributes differ: {sorted(keys_a ^ keys_b)}"
    for key in sorted(keys_a):
        if not same_values(a.attrs[key], b.attrs[key]):
            return f"{path}: attribute {key} differs: {a.attrs[key]!r} vs {b.attrs[key]!r}"
    if isinstance(a, h5py.Dataset) or isinstance(b, h5py.Dataset):
        if not (isinstance(a, h5py.Dataset) and isinstance(b, h5py.Dataset)):
            return f"{path}: a dataset in one file, a group in the other"
        if not same_values(a[()], b[()]):
            return f"{path}: values differ"
        return None
    if set(a) != set(b):
        return f"{path}: members differ: {sorted(set(a) ^ set(b))}"
    for name in sorted(a):
        difference = compare(a[name], b[name], path.rstrip("/") + "/" + name)
        if difference:
            return difference
    return None


def main():
    args = sys.argv[1:]
    while len(args) > 2 and args[0] == "--ignore":
        IGNORED_ROOT_ATTRIBUTES.add(args[1])
        args = args[2:]
    if len(args) != 2 or args[0].startswith("--"):
        sys.exit(__doc__)
    with h5py.File(args[0], "r") as a, h5py.File(args[1], "r") as b:
        difference = compare(a, b, "/")
    if difference:
        print(difference)
        sys.exit(1)


if __name__ == "__main__":
    main()
