#!/usr/bin/env python3
"""Radial and hoop stress of a circular specimen's zones, from a run's snapshot (docs/shape_study.md,
"The circular specimen").

    python3 validation/shape_study/circular_zones.py RUN_DIR [RUN_DIR ...] [--tag 2_consolidate]

For the interior (centroids inside the measurement circle) and the margin ring (between it and the
driven layer): sigma = -(1/A_zone) sum over the zone's grains g, over their contacts, of f_g (x) (x_c -
x_g), each term turned into the polar frame of its grain (radial, hoop), compression positive, Pa.
x_c is the midpoint of the contact's line in the contacts snapshot. Radii from summary.json (the
selection frame; the snapshot at consolidation end is before any shear, so the circle is a circle);
the driven layer is taken as circular_layer = 1 d_max thick (the default; summary.json does not say).
"""
import argparse
import json
import sys

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


def zone_stresses(run, tag):
    s = json.load(open(f"{run}/summary.json"))
    if s.get("boundary") != "circular":
        sys.exit(f"circular_zones: {run} is not a circular specimen")
    r_layer = s["circular_radius_m"] - s["circular_d_max_m"]
    r_meas = s["circular_measure_radius_m"]
    c, g = read(f"{run}/snapshot_{tag}_contacts.vtp"), read(f"{run}/snapshot_{tag}_grains.vtp")
    xg = vtk_to_numpy(g.GetPoints().GetData())[:, :2]
    area = vtk_to_numpy(g.GetPointData().GetArray("area"))
    pts = vtk_to_numpy(c.GetPoints().GetData())[:, :2]
    cd = c.GetCellData()
    force = vtk_to_numpy(cd.GetArray("normal_force"))[:, :2] + vtk_to_numpy(cd.GetArray("shear_force"))[:, :2]
    ga, gb = (vtk_to_numpy(cd.GetArray(k)).astype(int) for k in ("grain_a", "grain_b"))
    xc = 0.5 * (pts[0::2] + pts[1::2])
    centre = (xg * area[:, None]).sum(0) / area.sum()
    rg = np.linalg.norm(xg - centre, axis=1)
    out = {}
    for name, a, b in (("interior", 0.0, r_meas), ("margin ring", r_meas, r_layer)):
        sig = np.zeros((2, 2))
        for k in range(len(ga)):
            for grain, sign in ((ga[k], 1.0), (gb[k], -1.0)):
                if grain < 0 or not (a <= rg[grain] < b):
                    continue
                n = (xg[grain] - centre) / rg[grain]
                q = np.array([n, [-n[1], n[0]]])
                sig += q @ np.outer(sign * force[k], xc[k] - xg[grain]) @ q.T
        out[name] = sig / (np.pi * (b * b - a * a))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--tag", default="2_consolidate", help="snapshot tag (default: consolidation end)")
    a = ap.parse_args()
    for run in a.runs:
        z = zone_stresses(run, a.tag)
        print(run, "|", " | ".join("%s s_rr %.2f s_tt %.2f MPa" % (k, v[0, 0] / 1e6, v[1, 1] / 1e6) for k, v in z.items()))


if __name__ == "__main__":
    main()
