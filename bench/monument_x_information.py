#!/usr/bin/env python3
"""What fixes x (along the monument's row of stations) in a simulated scan: per object, the
points, those whose normal leans along x (|n_x| > 0.5), and each object's share of the x
information Σ a·n_x² and of the ground's Σ a·n_z², a = the area a point stands for (r² · the
cell's solid angle / |cos incidence|, as a voxel sample evens out density). Normals from the
grid neighbours (central differences, turned into the world by the header's axes), cells whose neighbours are missing or more than 5 cm
off in depth left out.

  asbuilt simulate --scene monument --stations 8 --grid 720x360 -o mon.ptx --labels mon.labels \\
      --truth mon.truth.json
  python3 bench/monument_x_information.py mon.ptx mon.labels mon.truth.json
Pure Python (no numpy); one line per station and object with a share of the x information
over 1 %.
"""
import json
import math
import struct
import sys


def stations(ptx_path):
    with open(ptx_path) as f:
        while True:
            line = f.readline()
            if not line:
                return
            cols, rows = int(line), int(f.readline())
            origin = [float(v) for v in f.readline().split()]
            axes = [[float(v) for v in f.readline().split()] for _ in range(3)]
            for _ in range(4):
                f.readline()
            pts = []
            for _ in range(cols * rows):
                v = f.readline().split()
                pts.append((float(v[0]), float(v[1]), float(v[2])))
            yield cols, rows, origin, axes, pts


def labels(path):
    with open(path, "rb") as f:
        assert f.read(8) == b"ASBLABEL"
        _, count = struct.unpack("<II", f.read(8))
        for _ in range(count):
            cols, rows = struct.unpack("<II", f.read(8))
            yield list(struct.unpack("<%di" % (cols * rows), f.read(4 * cols * rows)))


def main(ptx, lab, truth):
    names = {o["id"]: o["name"] for o in json.load(open(truth))["scene"]["objects"]}
    cell = math.radians(360 / 720) * math.radians(180 / 360)
    for k, ((cols, rows, origin, axes, pts), ids) in enumerate(zip(stations(ptx), labels(lab))):
        by = {}
        ix = iz = 0.0
        for c in range(1, cols - 1):
            for r in range(1, rows - 1):
                i = c * rows + r
                p = pts[i]
                if p == (0.0, 0.0, 0.0) or ids[i] < 0:
                    continue
                a, b = pts[i + rows], pts[i - rows]
                u, d = pts[i + 1], pts[i - 1]
                if (0.0, 0.0, 0.0) in (a, b, u, d):
                    continue
                rng = math.sqrt(p[0] ** 2 + p[1] ** 2 + p[2] ** 2)
                if any(abs(math.sqrt(q[0] ** 2 + q[1] ** 2 + q[2] ** 2) - rng) > 0.05
                       for q in (a, b, u, d)):
                    continue
                e1 = [a[j] - b[j] for j in range(3)]
                e2 = [u[j] - d[j] for j in range(3)]
                n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                     e1[0] * e2[1] - e1[1] * e2[0]]
                nn = math.sqrt(sum(v * v for v in n))
                if nn == 0:
                    continue
                n = [v / nn for v in n]
                cos_i = abs(sum(n[j] * p[j] for j in range(3))) / rng
                # The scanner's axes in the world (the PTX header): the normal in the world.
                n = [sum(n[j] * axes[j][m] for j in range(3)) for m in range(3)]
                area = rng * rng * cell / max(cos_i, 0.1)
                obj = ids[i] & 0x1FFFFFFF
                e = by.setdefault(obj, [0, 0, 0.0, 0.0])
                e[0] += 1
                e[1] += abs(n[0]) > 0.5
                e[2] += area * n[0] ** 2
                e[3] += area * n[2] ** 2
                ix += area * n[0] ** 2
                iz += area * n[2] ** 2
        print("station %d at (%.1f, %.1f): x information %.3g m² against the ground's z %.3g m² "
              "(ratio %.2g)" % (k, origin[0], origin[1], ix, iz, ix / iz))
        for obj, (count, along_x, x_info, _) in sorted(by.items(), key=lambda kv: -kv[1][2]):
            if x_info < 0.01 * ix:
                continue
            print("  %-14s %7d points, %6d with |n_x| > 0.5, %5.1f %% of the x information" %
                  (names.get(obj, str(obj)), count, along_x, 100 * x_info / ix))


if __name__ == "__main__":
    main(*sys.argv[1:4])
