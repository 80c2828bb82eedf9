#!/usr/bin/python3
"""A second reader of piv's MAT-files (not granudrop's, not matio): scipy.io.loadmat for
version 5, h5py for 7.3 (HDF5 inside, arrays stored transposed). Checks every variable against
the HDF5 output of the same run (read with h5py): x, y as meshgrid matrices of the grid; u, v,
snr, pkh, flag, u_mm_s, v_mm_s as ny×nx×nt; t as 1×nt; x_mm, y_mm. NaN equals NaN. Prints
"ok VERSION N" (N variables compared); exits 1 with the first mismatch.
Usage: mat_second_reader.py FIELD.mat FIELD.h5
"""
import sys

import h5py
import numpy as np


def fail(msg):
    print("mat_second_reader: " + msg)
    sys.exit(1)


def load_mat(path):
    with open(path, "rb") as f:
        head = f.read(19)
    if head == b"MATLAB 7.3 MAT-file":
        out = {}
        with h5py.File(path, "r") as h:
            for k in h.keys():
                a = h[k][()]
                # MATLAB is column-major: HDF5 holds the array with its dimensions reversed.
                out[k] = np.transpose(a) if a.dtype.kind == "f" else a
        return "7.3", out
    if head.startswith(b"MATLAB 5.0 MAT-file"):
        import scipy.io

        return "5", scipy.io.loadmat(path)
    fail("%s: neither a v5 nor a v7.3 MAT-file header: %r" % (path, head))


def same(name, got, want):
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    if got.shape != want.shape:
        # MATLAB may drop a trailing singleton dimension (one field).
        if got.shape + (1,) == want.shape:
            got = got.reshape(want.shape)
        else:
            fail("%s: shape %s, expected %s" % (name, got.shape, want.shape))
    ok = (got == want) | (np.isnan(got) & np.isnan(want))
    if not ok.all():
        fail("%s: %d of %d values differ" % (name, int((~ok).sum()), ok.size))


def main():
    version, m = load_mat(sys.argv[1])
    with h5py.File(sys.argv[2], "r") as h:
        x, y = h["x"][()], h["y"][()]
        gx, gy = np.meshgrid(x, y)
        xm, ym = np.meshgrid(h["x_mm"][()], h["y_mm"][()])
        want = {"x": gx, "y": gy, "x_mm": xm, "y_mm": ym}
        for mat_name, h5_name in (("u", "u"), ("v", "v"), ("snr", "snr"), ("pkh", "peak"),
                                  ("flag", "flag"), ("u_mm_s", "u_mm_s"), ("v_mm_s", "v_mm_s")):
            want[mat_name] = np.transpose(h[h5_name][()], (1, 2, 0))  # (nt, ny, nx) -> ny×nx×nt
        want["t"] = h["t"][()].reshape(1, -1)
    for k, w in want.items():
        if k not in m:
            fail("no variable %s" % k)
        same(k, m[k], w)
    print("ok %s %d" % (version, len(want)))


if __name__ == "__main__":
    main()
