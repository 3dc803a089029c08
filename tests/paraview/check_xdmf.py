"""Opens segflow XDMF sidecars with ParaView's default reader (pvbatch) and checks that the last
time step loads the values the HDF5 file holds: the particle positions and diameters of the
last DEM snapshot, and every field of the last continuum time step.

    pvbatch tests/paraview/check_xdmf.py RUN_DIR/dem_run.xdmf FIELDS_DIR/fields_tanh.xdmf ...

Exit status 0 when every file matches, 1 otherwise. Needs ParaView (Debian: paraview,
python3-paraview); not part of CI, which does not install ParaView (about 700 MB)."""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np
from paraview.simple import OpenDataFile, UpdatePipeline, servermanager
from vtk.numpy_interface import dataset_adapter as dsa


def leaves(obj):
    """The datasets of a (possibly nested) multiblock."""
    if obj.IsA("vtkMultiBlockDataSet"):
        for k in range(obj.GetNumberOfBlocks()):
            b = obj.GetBlock(k)
            if b is not None:
                yield from leaves(b)
    elif obj.IsA("vtkMultiPieceDataSet"):
        for k in range(obj.GetNumberOfPieces()):
            p = obj.GetPiece(k)
            if p is not None:
                yield from leaves(p)
    else:
        yield obj


def xml_last_grids(path):
    """For each top-level grid of the XDMF file, the last time step's datasets: attribute name
    (or "geometry") -> (HDF5 path, whether the path is sliced to one time step)."""
    root = ET.parse(path).getroot()
    out = []
    for top in root.find("Domain").findall("Grid"):
        grids = top.findall("Grid") if top.get("GridType") == "Collection" else [top]
        g = grids[-1]
        items = {}
        geo = g.find("Geometry")
        if geo is not None:
            t = geo.find("DataItem").text.strip()
            if ":" in t and "|" in t:  # static node coordinates (continuum) are not compared
                items["geometry"] = (t.split(":", 1)[1].split("|")[0], True)
        for a in g.findall("Attribute"):
            t = a.find("DataItem").text.strip()
            items[a.get("Name")] = (t.split(":", 1)[1].split("|")[0], "|" in t)
        out.append(items)
    return out


def check(path):
    path = os.path.abspath(path)  # the Xdmf3 reader resolves the .h5 relative to the file's folder
    src = OpenDataFile(path)
    times = list(src.TimestepValues) or [0.0]
    UpdatePipeline(time=times[-1], proxy=src)
    data = servermanager.Fetch(src)
    h5 = h5py.File(os.path.join(os.path.dirname(path), os.path.basename(path)[:-5] + ".h5"), "r")
    problems = []
    blocks = list(leaves(data))
    last = xml_last_grids(path)  # per top-level grid: {attribute or "geometry": (dataset, sliced)}
    expected_pts, expected_attr = [], {}
    for grid in last:
        for key, (dset, sliced) in grid.items():
            v = h5[dset][-1] if sliced else h5[dset][()]
            if key == "geometry":
                expected_pts.append(np.asarray(v).reshape(-1, np.asarray(v).shape[-1]))
            else:
                expected_attr.setdefault(key, []).append(np.asarray(v))
    # The default reader (Xdmf3ReaderS) merges the top-level grids into one dataset, in file order.
    if expected_pts and expected_pts[0].shape[-1] == 3:
        got_pts = np.concatenate([np.asarray(dsa.WrapDataObject(b).Points).reshape(-1, 3) for b in blocks
                                  if b.GetNumberOfPoints() > 0]) if any(b.GetNumberOfPoints() for b in blocks) else None
        want = np.concatenate(expected_pts)
        if got_pts is None or got_pts.shape != want.shape or not np.array_equal(got_pts, want):
            problems.append(f"points {None if got_pts is None else got_pts.shape} differ from the HDF5 {want.shape}")
    for name, parts in expected_attr.items():
        want = np.concatenate([p.ravel() for p in parts])
        got = []
        for b in blocks:
            w = dsa.WrapDataObject(b)
            arr = w.PointData[name] if name in w.PointData.keys() else (w.CellData[name] if name in w.CellData.keys() else None)
            if arr is not None:
                got.append(np.asarray(arr).ravel())
        if not got:
            problems.append(f"field {name} not loaded")
            continue
        got = np.concatenate(got)
        # Compared as sorted values: the reader may order a structured grid's cells its own way.
        if got.size != want.size or not np.array_equal(np.sort(got), np.sort(want)):
            problems.append(f"field {name} differs from the HDF5 data")
    what = f"{sum(b.GetNumberOfPoints() for b in blocks)} points, {sum(b.GetNumberOfCells() for b in blocks)} cells, " \
           f"fields {sorted(expected_attr)}"
    print(f"{'ok  ' if not problems else 'FAIL'} {path}: {type(src).__name__}, {len(times)} times, {what}")
    for p in problems:
        print("     " + p)
    return not problems


ok = all([check(p) for p in sys.argv[1:]]) and len(sys.argv) > 1
sys.exit(0 if ok else 1)
