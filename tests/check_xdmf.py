#!/usr/bin/env python3
"""check_xdmf.py: an independent reader of spoutflow's XDMF index: the file is well-formed XML,
every HDF5 data item names a file and dataset that exist, with the size the XDMF declares, and
the times increase. Usage: check_xdmf.py OUTDIR/particles.xdmf [min_frames]"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py


def main():
    path = sys.argv[1]
    min_frames = int(sys.argv[2]) if len(sys.argv) > 2 else 1
    root = ET.parse(path).getroot()           # raises on malformed XML
    assert root.tag == "Xdmf", root.tag
    base = os.path.dirname(path)
    grids = root.findall("./Domain/Grid/Grid")
    assert len(grids) >= min_frames, f"{len(grids)} frames, expected at least {min_frames}"
    times = [float(g.find("Time").get("Value")) for g in grids]
    assert times == sorted(times) and len(set(times)) == len(times), times
    items = 0
    for g in grids:
        for d in g.iter("DataItem"):
            if d.get("Format") != "HDF":
                continue
            fname, dset = d.text.strip().split(":", 1)
            dims = [int(x) for x in d.get("Dimensions").split()]
            with h5py.File(os.path.join(base, fname), "r") as f:
                assert dset in f, f"{fname} has no {dset}"
                n = f[dset].size
            want = 1
            for x in dims:
                want *= x
            assert n == want, f"{fname}:{dset} has {n} values, XDMF says {dims}"
            items += 1
    print(f"{path}: {len(grids)} frames, {items} HDF5 data items, all present")


if __name__ == "__main__":
    main()
