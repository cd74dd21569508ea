#!/usr/bin/env python3
"""Compare two motionkit results files (HDF5) exactly.

    compare_results.py A.h5 B.h5 [--exclude PATTERN]... [--max-diffs N]

Walks both files from the root: every group (its members, links included), every dataset
(HDF5 datatype, shape, values bit for bit: NaN equals NaN when the bits are the same, -0.0 is
not 0.0; compound datasets field by field, variable-length strings and arrays element by
element) and every attribute of both, recursively. Storage layout (chunking, compression,
fill value) is not compared: a merged file may be written differently and hold the same data.

Paths are printed as /group/dataset for objects and /group/dataset@attribute for attributes.
The objects and attributes in EXCLUDED (fnmatch patterns on those paths; --exclude adds more)
are not compared, present in one file or both. A string attribute holding a JSON object (the
root `config`) that differs is compared key by key, and its keys can be excluded as
PATH@ATTRIBUTE{KEY}, e.g. --exclude '/@config{output}'.

Prints each difference (at most --max-diffs, default 20, then a count) and exits 1 when
there is one, 0 when the files are equal, 2 on a usage error or a file that cannot be read.
"""

import argparse
import fnmatch
import json
import sys

import h5py
import numpy as np

# Root attributes that differ between any two runs (the time the file was written, the
# command that wrote it), and what `motionkit merge` may add at the root.
EXCLUDED = [
    "/@created",
    "/@command_line",
    "/@merge",
    "/@merge_*",
    "/merge",
]


class Comparison:
    def __init__(self, excluded, max_diffs):
        self.excluded = excluded
        self.max_diffs = max_diffs
        self.diffs = 0
        self.counts = {"groups": 0, "datasets": 0, "attributes": 0}

    def skip(self, path):
        return any(fnmatch.fnmatchcase(path, p) for p in self.excluded)

    def diff(self, path, what):
        self.diffs += 1
        if self.diffs <= self.max_diffs:
            print(f"{path}: {what}")

    # --- values -------------------------------------------------------------------------------

    def values(self, path, a, b):
        """Compares two numpy values (arrays or scalars) of the same datatype; a difference is
        reported once per path (the first differing element, and how many differ)."""
        a = np.asarray(a)
        b = np.asarray(b)
        if a.shape != b.shape:
            self.diff(path, f"shape {a.shape} != {b.shape}")
            return
        if a.dtype.names is not None or b.dtype.names is not None:
            na, nb = a.dtype.names or (), b.dtype.names or ()
            if na != nb:
                self.diff(path, f"compound fields {list(na)} != {list(nb)}")
                return
            for f in na:
                self.values(f"{path}[{f!r}]", a[f], b[f])
            return
        if a.dtype.kind == "O" or b.dtype.kind == "O":
            fa, fb = a.reshape(-1), b.reshape(-1)
            bad = [i for i in range(fa.size) if not same_object(fa[i], fb[i])]
            if bad:
                i = bad[0]
                where = np.unravel_index(i, a.shape) if a.shape else ()
                self.diff(path, f"{len(bad)} of {fa.size} values differ; first at {tuple(int(x) for x in where)}: "
                                f"{short(fa[i])} != {short(fb[i])}")
            return
        if a.dtype != b.dtype:
            self.diff(path, f"element type {a.dtype} != {b.dtype}")
            return
        # Bit for bit: compare the bytes of each element.
        isz = a.dtype.itemsize
        ba = np.ascontiguousarray(a).view(np.uint8).reshape(-1, isz) if a.size else np.empty((0, isz), np.uint8)
        bb = np.ascontiguousarray(b).view(np.uint8).reshape(-1, isz) if b.size else np.empty((0, isz), np.uint8)
        neq = np.any(ba != bb, axis=1)
        if neq.any():
            i = int(np.flatnonzero(neq)[0])
            where = tuple(int(x) for x in np.unravel_index(i, a.shape)) if a.shape else ()
            va, vb = a.reshape(-1)[i], b.reshape(-1)[i]
            self.diff(path, f"{int(neq.sum())} of {neq.size} values differ; first at {where}: "
                            f"{short(va)} != {short(vb)}{bits(va, vb)}")

    # --- attributes ---------------------------------------------------------------------------

    def attributes(self, path, oa, ob):
        names_a = set(oa.attrs.keys())
        names_b = set(ob.attrs.keys())
        for name in sorted(names_a | names_b):
            apath = f"{path}@{name}"
            if self.skip(apath):
                continue
            if name not in names_b:
                self.diff(apath, "attribute only in A")
                continue
            if name not in names_a:
                self.diff(apath, "attribute only in B")
                continue
            self.counts["attributes"] += 1
            ida, idb = oa.attrs.get_id(name), ob.attrs.get_id(name)
            ta, tb = ida.get_type(), idb.get_type()
            if not ta.equal(tb):
                self.diff(apath, f"datatype {describe_type(ida.dtype, ta)} != {describe_type(idb.dtype, tb)}")
                continue
            if ida.shape != idb.shape:
                self.diff(apath, f"shape {ida.shape} != {idb.shape}")
                continue
            va, vb = read_attr(oa, name), read_attr(ob, name)
            if isinstance(va, str) and isinstance(vb, str):
                if va != vb:
                    self.json_or_string(apath, va, vb)
                continue
            self.values(apath, va, vb)

    def json_or_string(self, path, a, b):
        try:
            ja, jb = json.loads(a), json.loads(b)
        except ValueError:
            ja = jb = None
        if isinstance(ja, dict) and isinstance(jb, dict):
            for k in sorted(set(ja) | set(jb)):
                if self.skip(f"{path}{{{k}}}"):
                    continue
                if k not in jb:
                    self.diff(f"{path}{{{k}}}", f"key only in A ({short(ja[k])})")
                elif k not in ja:
                    self.diff(f"{path}{{{k}}}", f"key only in B ({short(jb[k])})")
                elif ja[k] != jb[k]:
                    self.diff(f"{path}{{{k}}}", f"{short(ja[k])} != {short(jb[k])}")
            if ja == jb:  # same content, different text (key order, spacing)
                self.diff(path, f"JSON text differs: {short(a)} != {short(b)}")
            return
        self.diff(path, f"{short(a)} != {short(b)}")

    # --- objects ------------------------------------------------------------------------------

    def dataset(self, path, da, db):
        self.counts["datasets"] += 1
        self.attributes(path, da, db)
        ta, tb = da.id.get_type(), db.id.get_type()
        if not ta.equal(tb):
            self.diff(path, f"datatype {describe_type(da.dtype, ta)} != {describe_type(db.dtype, tb)}")
            return
        if da.shape != db.shape:
            self.diff(path, f"shape {da.shape} != {db.shape}")
            return
        if da.shape is None:  # null dataspace
            return
        self.values(path, read_dataset(da), read_dataset(db))

    def group(self, path, ga, gb):
        self.counts["groups"] += 1
        self.attributes(path, ga, gb)
        names_a, names_b = set(ga.keys()), set(gb.keys())
        for name in sorted(names_a | names_b):
            cpath = f"{path.rstrip('/')}/{name}"
            if self.skip(cpath):
                continue
            if name not in names_b:
                self.diff(cpath, f"{kind(ga, name)} only in A")
                continue
            if name not in names_a:
                self.diff(cpath, f"{kind(gb, name)} only in B")
                continue
            la, lb = ga.get(name, getlink=True), gb.get(name, getlink=True)
            if type(la) is not type(lb):
                self.diff(cpath, f"link {type(la).__name__} != {type(lb).__name__}")
                continue
            if isinstance(la, h5py.SoftLink):
                if la.path != lb.path:
                    self.diff(cpath, f"soft link to {la.path} != {lb.path}")
                continue
            if isinstance(la, h5py.ExternalLink):
                if (la.filename, la.path) != (lb.filename, lb.path):
                    self.diff(cpath, f"external link {la.filename}:{la.path} != {lb.filename}:{lb.path}")
                continue
            oa, ob = ga[name], gb[name]
            if isinstance(oa, h5py.Group) and isinstance(ob, h5py.Group):
                self.group(cpath, oa, ob)
            elif isinstance(oa, h5py.Dataset) and isinstance(ob, h5py.Dataset):
                self.dataset(cpath, oa, ob)
            elif isinstance(oa, h5py.Datatype) and isinstance(ob, h5py.Datatype):
                if not oa.id.equal(ob.id):
                    self.diff(cpath, "named datatypes differ")
            else:
                self.diff(cpath, f"{kind(ga, name)} in A, {kind(gb, name)} in B")


def kind(group, name):
    obj = group.get(name, getclass=True)
    return {h5py.Group: "group", h5py.Dataset: "dataset", h5py.Datatype: "named datatype"}.get(obj, "object")


def read_dataset(d):
    return d[()]


def read_attr(obj, name):
    v = obj.attrs[name]
    if isinstance(v, bytes):
        return v.decode("utf-8", "surrogateescape")
    return v


def same_object(x, y):
    """Elements of variable-length data: strings, bytes or arrays (vlen sequences)."""
    if isinstance(x, bytes):
        x = x.decode("utf-8", "surrogateescape")
    if isinstance(y, bytes):
        y = y.decode("utf-8", "surrogateescape")
    if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
        x, y = np.asarray(x), np.asarray(y)
        return (x.dtype == y.dtype and x.shape == y.shape
                and np.ascontiguousarray(x).tobytes() == np.ascontiguousarray(y).tobytes())
    return type(x) is type(y) and x == y


def describe_type(dtype, tid):
    cls = {h5py.h5t.INTEGER: "integer", h5py.h5t.FLOAT: "float", h5py.h5t.STRING: "string",
           h5py.h5t.COMPOUND: "compound", h5py.h5t.ENUM: "enum", h5py.h5t.VLEN: "vlen",
           h5py.h5t.ARRAY: "array", h5py.h5t.OPAQUE: "opaque", h5py.h5t.REFERENCE: "reference",
           h5py.h5t.BITFIELD: "bitfield"}.get(tid.get_class(), "class %d" % tid.get_class())
    return f"{cls} {dtype} ({tid.get_size()} bytes)"


def short(v, n=80):
    s = repr(v.item() if isinstance(v, np.generic) else v)
    return s if len(s) <= n else s[: n - 3] + "..."


def bits(a, b):
    """The raw bits of two differing floats, when their printed values look the same."""
    if isinstance(a, np.floating) and (repr(a) == repr(b) or (np.isnan(a) and np.isnan(b))):
        return f" (bits {a.tobytes().hex()} != {b.tobytes().hex()})"
    return ""


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a", metavar="A.h5")
    ap.add_argument("b", metavar="B.h5")
    ap.add_argument("--exclude", action="append", default=[], metavar="PATTERN",
                    help="another object or attribute path pattern not to compare (e.g. '/@config')")
    ap.add_argument("--max-diffs", type=int, default=20, metavar="N", help="differences printed (20)")
    args = ap.parse_args()
    try:
        fa = h5py.File(args.a, "r")
        fb = h5py.File(args.b, "r")
    except OSError as e:
        print(f"compare_results.py: cannot read: {e}", file=sys.stderr)
        return 2
    c = Comparison(EXCLUDED + args.exclude, args.max_diffs)
    with fa, fb:
        c.group("/", fa, fb)
    n = c.counts
    if c.diffs:
        if c.diffs > c.max_diffs:
            print(f"... and {c.diffs - c.max_diffs} more")
        print(f"DIFFERENT: {args.a} and {args.b}: {c.diffs} difference(s)")
        return 1
    print(f"equal: {args.a} and {args.b} ({n['groups']} groups, {n['datasets']} datasets, "
          f"{n['attributes']} attributes compared; not compared: {', '.join(c.excluded)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
