#!/usr/bin/env python3
"""Writes a render job of a tessellated sphere in a lit room, to time strata's
BVH on meshes: OUT/sphere.obj (a UV sphere of at least --triangles triangles)
and OUT/mesh.toml (the Cornell box's room and light, the sphere in place of
its boxes).

Usage: bench/render/mesh_scene.py OUT [--triangles 100000] [--size 256] [--spp 16]
Then:  build/strata run OUT/mesh.toml --out OUT/results
"""
import argparse
import math
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def uv_sphere(path, radius, min_triangles):
    # n rings and 2n segments give 4 n (n - 1) triangles.
    n = 2
    while 4 * n * (n - 1) < min_triangles:
        n += 1
    verts = [(0.0, 0.0, radius)]
    for i in range(1, n):
        theta = math.pi * i / n
        for j in range(2 * n):
            phi = math.pi * j / n
            verts.append((radius * math.sin(theta) * math.cos(phi),
                          radius * math.sin(theta) * math.sin(phi), radius * math.cos(theta)))
    verts.append((0.0, 0.0, -radius))
    faces = []
    ring = lambda i, j: 2 + (i - 1) * 2 * n + (j % (2 * n))  # 1-based
    for j in range(2 * n):
        faces.append((1, ring(1, j), ring(1, j + 1)))
    for i in range(1, n - 1):
        for j in range(2 * n):
            a, b, c, d = ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j)
            faces.append((a, d, c))
            faces.append((a, c, b))
    last = len(verts)
    for j in range(2 * n):
        faces.append((last, ring(n - 1, j + 1), ring(n - 1, j)))
    with open(path, "w") as f:
        for v in verts:
            f.write("v %.7g %.7g %.7g\n" % v)
        for t in faces:
            f.write("f %d %d %d\n" % t)
    return len(faces)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("--triangles", type=int, default=100000)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--spp", type=int, default=16)
    a = ap.parse_args()
    os.makedirs(a.out, exist_ok=True)
    count = uv_sphere(os.path.join(a.out, "sphere.obj"), 0.5, a.triangles)
    with open(os.path.join(ROOT, "configs", "cornell.toml")) as f:
        text = f.read()
    # The room and the light: everything before the first cube's table.
    text = text[: text.rindex("[[job.shapes]]", 0, text.index('type = "cube"'))]
    text = re.sub(r'name = "cornell"', 'name = "mesh"', text)
    text = re.sub(r"width = \d+", "width = %d" % a.size, text)
    text = re.sub(r"height = \d+", "height = %d" % a.size, text)
    text = re.sub(r"spp = \d+", "spp = %d" % a.spp, text)
    text += ('\n[[job.shapes]]\ntype = "mesh"\nfile = "sphere.obj"\nmaterial = "white"\n'
             'transform = [ { translate = [0, -0.45, 0] } ]\n')
    with open(os.path.join(a.out, "mesh.toml"), "w") as f:
        f.write(text)
    print("%s: %d triangles" % (os.path.join(a.out, "mesh.toml"), count))


if __name__ == "__main__":
    main()
