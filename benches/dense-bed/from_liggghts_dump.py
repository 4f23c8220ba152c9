#!/usr/bin/env python3
"""Turn a LIGGGHTS dump of a settled bed (id x y z radius vx vy vz) into a demx packing file
(id,radius,x,y,z,vx,vy,vz,wx,wy,wz), so that demx starts from the same particles: the
packing.csv that benches/dense-bed/dense_bed.toml loads (docs/performance.md).

usage: from_liggghts_dump.py bed_20000.dump packing.csv
"""
import sys

src, dst = sys.argv[1], sys.argv[2]
with open(src) as f:
    lines = f.read().splitlines()
start = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS")) + 1
cols = lines[start - 1].split()[2:]
rows = []
for l in lines[start:]:
    v = dict(zip(cols, l.split()))
    rows.append((int(v["id"]), v["radius"], v["x"], v["y"], v["z"], v["vx"], v["vy"], v["vz"]))
rows.sort()
with open(dst, "w") as f:
    f.write("id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + ",0,0,0\n")
print(f"{len(rows)} particles -> {dst}")
