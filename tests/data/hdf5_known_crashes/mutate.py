#!/usr/bin/python3
"""Byte-level mutation of a small valid motionkit results file, aimed at HDF5's own structures.

    mutate.py BASE.h5 OUTDIR --motionkit PATH [--seed N] [--count N] [--timeout S]

Each mutant changes 1-3 places (a random byte, a bit, 0x00 or 0xff runs, large 32/64-bit
values) inside one structure of BASE: the superblock, an object header (and each attribute
message in it), the global heap collection (its object size fields above all), or a v1 B-tree
node, symbol table node or local heap. `motionkit info MUTANT` runs in a child process with a
timeout; a mutant that ends on a signal or outlives the timeout is copied to OUTDIR with a
line in OUTDIR/found.tsv (file, outcome, structure, changes). Everything else (exit 0, 1, 2)
is a handled input. The same BASE, seed and count give the same mutants.

Needs python3-h5py (to find the object headers). How the files in this folder were made, and
what each one does to HDF5 1.10.8: docs/reliability.md, "Untrusted HDF5 input".
"""

import argparse
import os
import random
import re
import shutil
import signal
import struct
import subprocess
import sys
import tempfile

import h5py


def regions(path):
    """(label, start, end) byte ranges of BASE's HDF5 structures."""
    data = open(path, "rb").read()
    out = [("superblock", 0, min(96, len(data)))]
    headers = {}
    with h5py.File(path, "r") as f:
        def note(name):
            info = h5py.h5o.get_info(f[name].id)
            headers[name] = (info.addr, info.hdr.space.total)
        headers["/"] = (h5py.h5o.get_info(f.id).addr, h5py.h5o.get_info(f.id).hdr.space.total)
        f.visit(note)
    for name, (addr, size) in sorted(headers.items()):
        end = min(len(data), addr + 16 + size)
        out.append(("ohdr " + name, addr, end))
        # Version 1 header: 16-byte prefix, then messages of type u16, size u16, flags u8, 3 reserved.
        at = addr + 16
        while at + 8 <= end:
            kind, size_m = struct.unpack_from("<HH", data, at)
            if kind == 0x000C:
                out.append(("attr " + name, at, min(end, at + 8 + size_m)))
            if size_m == 0 and kind == 0:
                break
            at += 8 + size_m
    for sig, label, span in ((b"TREE", "btree", 544), (b"SNOD", "snod", 328), (b"HEAP", "lheap", 32)):
        for m in re.finditer(re.escape(sig), data):
            out.append((label, m.start(), min(len(data), m.start() + span)))
    for m in re.finditer(b"GCOL", data):
        size = struct.unpack_from("<Q", data, m.start() + 8)[0]
        end = min(len(data), m.start() + max(16, size))
        out.append(("gheap", m.start(), end))
        # Heap objects: index u16, refcount u16, 4 reserved, size u64, data padded to 8.
        at = m.start() + 16
        while at + 16 <= end:
            index, _, _, osize = struct.unpack_from("<HHIQ", data, at)
            if index == 0:
                break
            out.append(("gheap object size", at + 8, at + 16))
            at += 16 + ((osize + 7) // 8) * 8
    return data, out


def mutate(data, region, rng):
    label, start, end = region
    out = bytearray(data)
    changes = []
    for _ in range(rng.randint(1, 3)):
        at = rng.randrange(start, end)
        op = rng.randrange(6)
        if op == 0:
            value = bytes([rng.randrange(256)])
        elif op == 1:
            value = bytes([out[at] ^ (1 << rng.randrange(8))])
        elif op == 2:
            value = b"\xff" * rng.choice((1, 2, 4, 8))
        elif op == 3:
            value = b"\x00" * rng.choice((1, 2, 4, 8))
        elif op == 4:
            value = struct.pack("<I", rng.choice((0x7FFFFFFF, 0x80000000, 0xFFFFFFFE, 0x10000, len(data))))
        else:
            value = struct.pack("<Q", rng.choice((1 << 40, 1 << 62, (1 << 64) - 2, len(data) * 2)))
        value = value[: len(out) - at]
        out[at : at + len(value)] = value
        changes.append("%d=%s" % (at, value.hex()))
    return bytes(out), label + ": " + ",".join(changes)


def run(motionkit, path, timeout):
    """'ok', 'signal N' or 'timeout'."""
    try:
        proc = subprocess.run([motionkit, "info", path], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return "timeout"
    if proc.returncode < 0:
        return "signal %d (%s)" % (-proc.returncode, signal.Signals(-proc.returncode).name)
    return "ok"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("base")
    parser.add_argument("outdir")
    parser.add_argument("--motionkit", required=True)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--count", type=int, default=500)
    parser.add_argument("--timeout", type=float, default=5.0)
    args = parser.parse_args()
    data, found_regions = regions(args.base)
    rng = random.Random(args.seed)
    os.makedirs(args.outdir, exist_ok=True)
    found = 0
    with tempfile.TemporaryDirectory() as work, open(os.path.join(args.outdir, "found.tsv"), "a") as log:
        mutant = os.path.join(work, "mutant.h5")
        for i in range(args.count):
            region = rng.choice(found_regions)
            bytes_out, description = mutate(data, region, rng)
            with open(mutant, "wb") as f:
                f.write(bytes_out)
            outcome = run(args.motionkit, mutant, args.timeout)
            if outcome == "ok":
                continue
            found += 1
            name = "seed%d-%04d.h5" % (args.seed, i)
            shutil.copy(mutant, os.path.join(args.outdir, name))
            log.write("%s\t%s\t%s\n" % (name, outcome, description))
            log.flush()
            print(name, outcome, description, flush=True)
    print("%d of %d mutants crashed or hung" % (found, args.count), file=sys.stderr)


if __name__ == "__main__":
    main()
