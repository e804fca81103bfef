#!/usr/bin/env python3
"""Writes the airframe mesh (Wavefront OBJ, one object per part) in the body frame B.

B: origin at the CoM, x forward along the cutter arm, y left, z up, metres. Dimensions follow the
default robot (assets/robots/pruner.yaml): rotors on an X at 0.55 m, ducts at y = +-0.30 m, the saw
contact point at (0.70, 0, -0.12). Each part is convex, so the physics takes one hull per part.

The saw blade is its own body (it spins on a hinge at the arm tip), so it goes to its own file,
saw_blade.obj, in the blade frame: origin at the blade centre, z along the spin axis.

Usage: scripts/make_airframe_mesh.py [OUT_DIR]   (default: assets/meshes)
"""
import math
import os
import sys

SEGMENTS = 24


def box(cx, cy, cz, sx, sy, sz, yaw=0.0):
    """Eight corners and twelve triangles of a box centred at c, sizes s, turned by yaw about z."""
    c, s = math.cos(yaw), math.sin(yaw)
    verts = []
    for dz in (-0.5, 0.5):
        for dy in (-0.5, 0.5):
            for dx in (-0.5, 0.5):
                x, y = dx * sx, dy * sy
                verts.append((cx + c * x - s * y, cy + s * x + c * y, cz + dz * sz))
    quads = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return verts, quads


def cylinder(cx, cy, cz, radius, length, axis):
    """A closed cylinder along axis 'x' or 'z', centred at c."""
    verts, faces = [], []
    for end in (-0.5, 0.5):
        for k in range(SEGMENTS):
            a = 2.0 * math.pi * k / SEGMENTS
            u, v, w = radius * math.cos(a), radius * math.sin(a), end * length
            verts.append((cx + w, cy + u, cz + v) if axis == "x" else (cx + u, cy + v, cz + w))
    n = SEGMENTS
    for k in range(n):
        k2 = (k + 1) % n
        faces.append((k, k2, n + k2, n + k))
    faces.append(tuple(reversed(range(n))))
    faces.append(tuple(range(n, 2 * n)))
    return verts, faces


def parts():
    arm = 0.55
    a = arm / math.sqrt(2.0)
    out = [("hull", box(0.0, 0.0, 0.0, 0.42, 0.30, 0.16))]
    for i, (x, y) in enumerate([(a, -a), (a, a), (-a, a), (-a, -a)], start=1):
        yaw = math.atan2(y, x)
        out.append((f"arm{i}", box(0.5 * x, 0.5 * y, 0.04, arm, 0.04, 0.03, yaw)))
        out.append((f"rotor{i}", cylinder(x, y, 0.08, 0.30, 0.015, "z")))
    for side, y in (("left", 0.30), ("right", -0.30)):
        out.append((f"duct_{side}", cylinder(-0.02, y, 0.0, 0.07, 0.16, "x")))
    out.append(("cutter_arm", box(0.42, 0.0, -0.05, 0.44, 0.05, 0.04)))
    out.append(("saw_motor", cylinder(0.625, 0.0, -0.085, 0.022, 0.05, "z")))
    for side, y in (("left", 0.20), ("right", -0.20)):
        out.append((f"leg_{side}", box(0.0, y, -0.17, 0.04, 0.03, 0.18)))
        out.append((f"skid_{side}", box(0.0, y, -0.27, 0.50, 0.04, 0.03)))
    return out


def blade_parts():
    """The 150 mm blade (plate 1.4 mm; the teeth set the 2 mm kerf), centred, axis z."""
    return [("saw_blade", cylinder(0.0, 0.0, 0.0, 0.075, 0.002, "z"))]


def write_obj(path, header, part_list):
    lines = [f"# {header}", "# made by scripts/make_airframe_mesh.py"]
    base = 1
    for name, (verts, faces) in part_list:
        lines.append(f"o {name}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in verts]
        lines += ["f " + " ".join(str(base + i) for i in face) for face in faces]
        base += len(verts)
    tmp = path + ".tmp"
    with open(tmp, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


def main(argv):
    out_dir = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "assets", "meshes")
    write_obj(os.path.join(out_dir, "airframe.obj"), "skyprune airframe, body frame B (x forward, y left, z up), metres", parts())
    write_obj(os.path.join(out_dir, "saw_blade.obj"), "skyprune saw blade, blade frame (origin at its centre, z = spin axis), metres", blade_parts())


if __name__ == "__main__":
    main(sys.argv)
