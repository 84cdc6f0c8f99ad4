#!/usr/bin/env python3
"""Writes the sampler horn of in.horn (an open cylinder: radius Rh, length Lh, axis z, centred on
the origin) as an ASCII STL mesh, for `fix wall/pkd stl` (in.horn's `horn_mesh` variable).

The circle is an inscribed polygon of `--sides` sides (vertices on the radius), the length cut
into rings of about `--ring` metres, each quad two facets. The mesh's distance from the axis
lies between Rh cos(pi/sides) (mid-facet) and Rh (on an edge): the faceting error is
Rh (1 - cos(pi/sides)), 2.3e-6 m for the defaults (Rh 0.03 m, 256 sides), 0.09% of a 5 mm
grain's radius and 2% of the largest overlap of the horn shot (0.044 of the radius). in.horn
puts the mesh in place with `origin`, as its analytic horn.

    ../../.venv/bin/python make_horn_stl.py                     # horn.R0.03.L0.1.n256.stl
    ../../.venv/bin/python make_horn_stl.py --radius 0.10 --length 0.1 --out flight.stl
"""

import argparse
import math
from pathlib import Path


def faceting_error(radius, sides):
    """Largest radial distance between the polygon's facets and the circle."""
    return radius * (1 - math.cos(math.pi / sides))


def default_name(radius, length, sides):
    return f"horn.R{radius:g}.L{length:g}.n{sides}.stl"


def rings_for(length, ring):
    return max(1, round(length / ring))


def horn_facets(radius, length, sides, rings):
    """The facets (three (x, y, z) corners each, counter-clockwise seen from the axis) of an
    open cylinder about z from -length/2 to length/2."""
    angles = [2 * math.pi * i / sides for i in range(sides)]
    ring_xy = [(radius * math.cos(a), radius * math.sin(a)) for a in angles]
    zs = [-0.5 * length + length * k / rings for k in range(rings + 1)]
    for k in range(rings):
        z0, z1 = zs[k], zs[k + 1]
        for i in range(sides):
            (x0, y0), (x1, y1) = ring_xy[i], ring_xy[(i + 1) % sides]
            a, b, c, d = (x0, y0, z0), (x1, y1, z0), (x1, y1, z1), (x0, y0, z1)
            yield a, c, b
            yield a, d, c


def write_stl(path, facets, name="mesh"):
    """Writes facets (three (x, y, z) corners each) to path as an ASCII STL file, the corners
    in full double precision; returns the number of facets."""
    out = [f"solid {name}"]
    for tri in facets:
        (ax, ay, az), (bx, by, bz), (cx, cy, cz) = tri
        nx, ny, nz = ((by - ay) * (cz - az) - (bz - az) * (cy - ay),
                      (bz - az) * (cx - ax) - (bx - ax) * (cz - az),
                      (bx - ax) * (cy - ay) - (by - ay) * (cx - ax))
        n = math.sqrt(nx * nx + ny * ny + nz * nz)
        out.append(f"facet normal {nx / n:.9g} {ny / n:.9g} {nz / n:.9g}")
        out.append("outer loop")
        out += [f"vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in tri]
        out += ["endloop", "endfacet"]
    out.append(f"endsolid {name}")
    Path(path).write_text("\n".join(out) + "\n")
    return (len(out) - 2) // 7


def write_horn_stl(path, radius, length, sides=256, ring=0.004):
    """Writes the horn to path; returns the number of facets."""
    return write_stl(path, horn_facets(radius, length, sides, rings_for(length, ring)), "horn")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--radius", type=float, default=0.03, help="horn radius Rh (m), in.horn's 0.03")
    ap.add_argument("--length", type=float, default=0.1, help="horn length Lh (m), in.horn's 0.1")
    ap.add_argument("--sides", type=int, default=256, help="sides of the polygon (256)")
    ap.add_argument("--ring", type=float, default=0.004,
                    help="length of a ring of facets along the axis (m, 0.004: about the "
                         "projectile's radius, the cell of the mesh's search grid)")
    ap.add_argument("--out", type=Path, help="file (default horn.R<Rh>.L<Lh>.n<sides>.stl)")
    args = ap.parse_args()
    out = args.out or Path(default_name(args.radius, args.length, args.sides))
    n = write_horn_stl(out, args.radius, args.length, args.sides, args.ring)
    print(f"{out}: {n} facets, faceting error {faceting_error(args.radius, args.sides):.3g} m")


if __name__ == "__main__":
    main()
