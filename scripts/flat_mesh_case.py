#!/usr/bin/env python3
"""Writes a flat square mesh wall of about N triangles (a binary STL) and a case that drops one
sphere on it, for timing mesh walls of any size (docs/performance.md "Mesh walls").

    python3 scripts/flat_mesh_case.py N OUTDIR   # writes OUTDIR/flat_N.stl and OUTDIR/flat_N.toml

The mesh is 1 m x 1 m in z = 0, k x k squares of two triangles each (k = round(sqrt(N / 2))); the
sphere (radius 5 mm) starts 20 mm above its middle and falls under gravity for 0.1 s, bouncing,
with a snapshot (HDF5 and VTK, walls included) every 5 ms: 21 frames over 1,718 steps.
"""
import math
import struct
import sys
from pathlib import Path


def write_stl(path, k):
    h = 1.0 / k
    with open(path, "wb") as f:
        f.write(b"demx flat mesh".ljust(80, b" "))
        f.write(struct.pack("<I", 2 * k * k))
        for i in range(k):
            for j in range(k):
                x0, y0 = -0.5 + i * h, -0.5 + j * h
                x1, y1 = x0 + h, y0 + h
                for tri in (((x0, y0), (x1, y0), (x1, y1)), ((x0, y0), (x1, y1), (x0, y1))):
                    f.write(struct.pack("<3f", 0.0, 0.0, 1.0))
                    for x, y in tri:
                        f.write(struct.pack("<3f", x, y, 0.0))
                    f.write(b"\0\0")


CASE = """# A sphere dropped on a flat mesh of {n} triangles (scripts/flat_mesh_case.py).
version = 1
name = "flat_{n}"

[simulation]
duration = 0.1
dt_fraction = 0.05
gravity = [0.0, 0.0, -9.81]

[output]
snapshot_interval = 0.005

[contact]
law = "linear"
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"
attraction = false

[[material]]
name = "glass"
density = 2500.0

[[material]]
name = "steel"
density = 7800.0

[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5

[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.00123, 0.00456, 0.025], velocity = [0.0, 0.0, 0.0] }}]

[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "mesh", file = "flat_{n}.stl" }}
"""


def main():
    n, out = int(sys.argv[1]), Path(sys.argv[2])
    k = max(1, round(math.sqrt(n / 2)))
    out.mkdir(parents=True, exist_ok=True)
    write_stl(out / f"flat_{n}.stl", k)
    (out / f"flat_{n}.toml").write_text(CASE.format(n=n))
    print(f"{out}/flat_{n}.toml: {2 * k * k} triangles")


if __name__ == "__main__":
    main()
