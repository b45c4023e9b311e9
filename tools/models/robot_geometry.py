#!/usr/bin/env python3
"""Prints the contact and collision geometry the scenarios use for a robot whose URDF has only meshes, measured
on the collision meshes of the robot's registry package (the wheel `cargo xtask models` fetched into the model
cache; `models/registry.json` pins its hash).

Talos (example-robot-data 6.0.0, talos_data):
- sole: the footprint of `meshes/v2/ankle_X_collision.stl` (the mesh of `leg_*_6_link`, in that link's frame):
  the x-y bounding rectangle of the vertices within `--sole-tol` (2 mm) of the mesh's lowest point, and that
  lowest point's height;
- chest: the axis-aligned bounding box of `meshes/torso/torso_2_collision.STL` (in `torso_2_link`'s frame).

Usage: python3 tools/models/robot_geometry.py [--cache ~/.cache/mrqp/models] [--sole-tol 0.002]
"""
import argparse
import os
import struct
import zipfile

PREFIX = "cmeel.prefix/share/example-robot-data/robots/talos_data/meshes/"


def stl_vertices(data):
    if data[:5] == b"solid" and b"facet" in data[:400]:
        return [tuple(map(float, l.split()[1:4])) for l in data.decode().splitlines() if l.strip().startswith("vertex")]
    n = struct.unpack("<I", data[80:84])[0]
    out = []
    for i in range(n):
        f = struct.unpack("<12f", data[84 + 50 * i : 84 + 50 * i + 48])
        out += [f[3:6], f[6:9], f[9:12]]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cache", default=os.environ.get("MRQP_MODEL_CACHE", os.path.expanduser("~/.cache/mrqp/models")))
    ap.add_argument("--sole-tol", type=float, default=0.002)
    a = ap.parse_args()
    wheel = os.path.join(a.cache, "wheels", "example_robot_data-6.0.0-0-py3-none-any.whl")
    z = zipfile.ZipFile(wheel)
    vs = stl_vertices(z.read(PREFIX + "v2/ankle_X_collision.stl"))
    zmin = min(v[2] for v in vs)
    low = [v for v in vs if v[2] < zmin + a.sole_tol]
    x0, x1 = min(v[0] for v in low), max(v[0] for v in low)
    y0, y1 = min(v[1] for v in low), max(v[1] for v in low)
    print(f"talos sole (leg_*_6_link): centre [{(x0 + x1) / 2!r}, {(y0 + y1) / 2!r}, {zmin!r}], "
          f"half [{(x1 - x0) / 2!r}, {(y1 - y0) / 2!r}]  ({len(low)} vertices within {a.sole_tol} m)")
    vs = stl_vertices(z.read(PREFIX + "torso/torso_2_collision.STL"))
    lo = [min(v[i] for v in vs) for i in range(3)]
    hi = [max(v[i] for v in vs) for i in range(3)]
    print(f"talos chest (torso_2_link): centre {[(l + h) / 2 for l, h in zip(lo, hi)]!r}, "
          f"half {[(h - l) / 2 for l, h in zip(lo, hi)]!r}")


if __name__ == "__main__":
    main()
