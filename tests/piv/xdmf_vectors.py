#!/usr/bin/python3
"""A second reader of piv's XDMF sidecar (not granudrop's): Python's XML parser and h5py.

Finds every Vector attribute the way an XDMF reader does (a grid's Attribute with
AttributeType="Vector", its HDF DataItem, through a HyperSlab when there is one), reads it from
the HDF5 file with h5py and checks it against the scalar u and v attributes of the same grid:
same grid shape (the 2DRectMesh's Dimensions), 3 components, components 0 and 1 equal to the
velocity the grid's scalars give (u_mm_s, v_mm_s when the vector's units are mm/s, else u, v),
component 2 zero. Prints one line per grid and "ok N" at the end; exits 1 on the first mismatch.
Usage: xdmf_vectors.py FIELD.xdmf
"""
import math
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def fail(msg):
    print("xdmf_vectors: " + msg)
    sys.exit(1)


def hdf_item(item, folder):
    """(file, dataset path, slab or None) of a DataItem, as XDMF resolves it."""
    if item.get("ItemType") == "HyperSlab":
        kids = item.findall("DataItem")
        if len(kids) != 2:
            fail("a HyperSlab without its two DataItems")
        sel = np.array(kids[0].text.split(), dtype=int).reshape(3, -1)
        f, ds, _ = hdf_item(kids[1], folder)
        return f, ds, sel
    if item.get("Format") != "HDF":
        fail("an attribute DataItem that is not HDF")
    name, path = item.text.strip().split(":", 1)
    return os.path.join(folder, name), path, None


def read(item, folder):
    f, ds, sel = hdf_item(item, folder)
    with h5py.File(f, "r") as h:
        data = h[ds][()]
        units = h[ds].attrs.get("units", b"")
    if isinstance(units, bytes):
        units = units.decode()
    if sel is not None:
        start, stride, count = sel
        idx = tuple(slice(s, s + st * c, st) for s, st, c in zip(start, stride, count))
        data = data[idx].reshape(tuple(count))
        data = data.reshape(tuple(c for c in count if c != 1) or (1,))
    return data, units


def main():
    path = sys.argv[1]
    folder = os.path.dirname(os.path.abspath(path))
    root = ET.parse(path).getroot()
    checked = 0
    for grid in root.iter("Grid"):
        if grid.get("GridType") == "Collection":
            continue
        dims = tuple(int(d) for d in grid.find("Topology").get("Dimensions").split())
        attrs = {a.get("Name"): a for a in grid.findall("Attribute")}
        vectors = [a for a in attrs.values() if a.get("AttributeType") == "Vector"]
        if not vectors:
            fail("grid %s has no Vector attribute" % grid.get("Name"))
        for a in vectors:
            vec, units = read(a.find("DataItem"), folder)
            if vec.shape != dims + (3,):
                fail("%s: shape %s, grid %s" % (a.get("Name"), vec.shape, dims))
            prefix = "mean_" if a.get("Name").startswith("mean_") else ""
            uname, vname = ("u_mm_s", "v_mm_s") if units == "mm/s" else ("u", "v")
            u, _ = read(attrs[prefix + uname].find("DataItem"), folder)
            v, _ = read(attrs[prefix + vname].find("DataItem"), folder)
            for c, want in ((0, u), (1, v)):
                got = vec[..., c]
                same = (got == want) | (np.isnan(got) & np.isnan(want))
                if not same.all():
                    fail("%s component %d differs from %s" % (a.get("Name"), c, prefix + (uname, vname)[c]))
            if np.any(vec[..., 2] != 0):
                fail("%s: component 2 is not zero" % a.get("Name"))
            finite = int(np.isfinite(vec[..., 0]).sum())
            print("%s %s %s units=%s finite=%d" % (grid.get("Name"), a.get("Name"), vec.shape, units, finite))
            checked += 1
    print("ok %d" % checked)


if __name__ == "__main__":
    main()
