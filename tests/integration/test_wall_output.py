"""fix wall/pkd's output: the global array of one row per wall, compute
wall/pkd/atom, the vtk keyword's wall files, and stl smooth-angle.

1. Two spheres resting on two of a wall file's three walls: each row holds its sphere's weight
   (as the force on the wall, -m g z) and its torque about that wall's origin, one contact; the
   untouched wall's row is 0; the global vector is the rows' sum to the bit; the per-atom
   compute gives each sphere's contact and the force on it, and its sum over atoms is minus the
   vector's force; 1 rank and 2 (one sphere on each) print the same numbers. An STL mesh's row
   has its torque about the mesh's origin shift.
2. A bed of spheres against a floor and a silo wall (two walls) and an STL mesh (another fix):
   rows, vector and compute agree through 1 and 2 ranks and a restart.
3. vtk: every wall type, moving, written at setup and every N steps: each file parses, its
   points lie on their walls (the cell field names the wall), a moving wall's points move by
   v t, an STL mesh's too; 2 ranks write the same file as 1.
4. stl smooth-angle: a sphere in a 40-degree concave crease touches both faces at the default
   30 degrees (and at 39), one at smooth-angle 45 (on 1 and 2 ranks).
5. Bad input: ERRORs naming the keyword and value (two of them on 2 ranks too).
"""

import math
import re

import pkdtest

DENSITY, KN, G = 2500.0, 1.0e4, 9.81
WORKDIR = pkdtest.WORK / "wall_output"


def mass(r):
    return DENSITY * 4.0 / 3.0 * math.pi * r**3


def tau(m, en=0.5):
    return pkdtest.contact_time(KN, en, m)


def values(run, prefix):
    """The 'PKD name v1 v2 ...' lines starting with prefix: {name: [floats]} (the run's own
    parser reads one value a line)."""
    out = {}
    for line in run.output.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] == "PKD" and parts[1].startswith(prefix):
            out[parts[1]] = [float(v) for v in parts[2:]]
    return out


def print_rows(fix, nrows, compute=None, atoms=()):
    lines = [f'print "PKD row{i} ' + " ".join(f"$(f_{fix}[{i}][{j}]:%.17g)" for j in range(1, 8))
             + '"' for i in range(1, nrows + 1)]
    lines.append(f'print "PKD vec ' + " ".join(f"$(f_{fix}[{j}]:%.17g)" for j in range(1, 8))
                 + '"')
    if compute:
        lines.append(f'print "PKD sum_{compute} ' +
                     " ".join(f"$(c_sum_{compute}[{j}]:%.17g)" for j in range(1, 5)) + '"')
        # (an atom's value by its ID: through an atom-style variable per column)
        lines += [f"variable {compute}_{j} atom c_{compute}[{j}]" for j in range(1, 5) if atoms]
        for a in atoms:
            lines.append(f'print "PKD atom{a}_{compute} ' +
                         " ".join(f"$(v_{compute}_{j}[{a}]:%.17g)" for j in range(1, 5)) + '"')
    return "\n".join(lines) + "\n"


# --- 1. two spheres on two of three walls --------------------------------------------------
RA, RB = 0.01, 0.008
A = (-0.045, 0.007)    # on the disk about (-0.05, 0, 0)
B = (0.07, 0.004)      # on the rectangle from (0.05, -0.02, -0.01)
DISK_O, RECT_O = (-0.05, 0.0, 0.0), (0.05, -0.02, -0.01)
THREE_WALLS = f"""wall type disk origin {DISK_O[0]} {DISK_O[1]} {DISK_O[2]} orient 0 0 1 radius 0.03
wall type rectangle origin {RECT_O[0]} {RECT_O[1]} {RECT_O[2]} vertex1 0.04 0 0 vertex2 0 0.04 0
wall type plane origin 0 0 -0.15 orient 0 0 1
"""
TWO = pkdtest.SPHERES_HEAD + """processors * 1 1
region box block -0.2 0.2 -0.2 0.2 -0.2 0.2
create_box 1 box
create_atoms 1 single {ax} {ay} {az:.17g}
create_atoms 1 single {bx} {by} {bz:.17g}
set atom 1 diameter {da:.17g} density {rho}
set atom 2 diameter {db:.17g} density {rho}
pair_style ssdem
pair_coeff * * kn {kn} en 0.5 et 0.5 mus 0.5 mur 0 mut 0
fix w all wall/pkd file three.walls
fix g all gravity {g} vector 0 0 -1
fix 1 all nve/sphere
compute wa all wall/pkd/atom w
compute sum_wa all reduce sum c_wa[1] c_wa[2] c_wa[3] c_wa[4]
fix rows all ave/time 100 1 100 f_w[3] f_w[7] mode vector file rows.txt
thermo_style custom step f_w[1][3] f_w[2][3] c_sum_wa[4]
thermo 1000
timestep {h:.17g}
run {steps}
"""


def two_spheres(nprocs):
    h = tau(mass(RB)) / 50.0
    steps = int(0.2 / h)
    deck = TWO.format(ax=A[0], ay=A[1],
                      az=RA * 1.01, bx=B[0], by=B[1], bz=RECT_O[2] + RB * 1.01, da=2 * RA,
                      db=2 * RB, rho=DENSITY, kn=KN, g=G, h=h, steps=steps)
    deck += print_rows("w", 3, "wa", atoms=(1, 2))
    r = pkdtest.run(deck, f"wall_output/two_{nprocs}", nprocs=nprocs,
                    files={"three.walls": THREE_WALLS})
    out = values(r, "")
    # fix ave/time mode vector: the last block, a row per wall (its z force and contacts)
    lines = [ln.split() for ln in (r.workdir / "rows.txt").read_text().splitlines()
             if ln.strip() and not ln.startswith("#")]
    out["ave_time"] = [[float(v) for v in ln[1:]] for ln in lines[-3:]]
    return out


def case_rows_per_wall():
    """Each wall's row is its sphere's weight and torque; the vector is the rows' sum."""
    out = {n: two_spheres(n) for n in (1, 2)}
    v = out[1]
    ma, mb = mass(RA), mass(RB)
    # the force on the wall is the sphere's weight, downwards; the torque about the wall's
    # origin is arm x F with the arm from the origin to the contact point (x, y, plane z)
    expect = {
        "row1": (0, 0, -ma * G, -(A[1] - DISK_O[1]) * ma * G, (A[0] - DISK_O[0]) * ma * G, 0, 1),
        "row2": (0, 0, -mb * G, -(B[1] - RECT_O[1]) * mb * G, (B[0] - RECT_O[0]) * mb * G, 0, 1),
    }
    for row, want in expect.items():
        for k, (got, w) in enumerate(zip(v[row], want)):
            scale = mb * G * 0.1
            assert abs(got - w) <= 1e-9 * scale, f"{row}[{k + 1}]: {got!r}, expected {w!r}"
    assert v["row3"] == [0.0] * 7, f"the untouched wall's row: {v['row3']}"
    total = [v["row1"][k] + v["row2"][k] + v["row3"][k] for k in range(7)]
    assert v["vec"] == total, f"vector {v['vec']} is not the rows' sum {total}"
    # per atom: one contact each, the force on the sphere minus its wall's row's
    for atom, row in (("atom1_wa", "row1"), ("atom2_wa", "row2")):
        assert v[atom][0] == 1.0, f"{atom}: {v[atom][0]} contacts"
        assert v[atom][1:] == [-f for f in v[row][:3]], f"{atom}: {v[atom]} vs {row} {v[row]}"
    assert v["sum_wa"][1:] == [-f for f in v["vec"][:3]] and v["sum_wa"][0] == v["vec"][6], \
        f"compute sum {v['sum_wa']} vs vector {v['vec']}"
    for k, row in enumerate(v["ave_time"]):
        want = (v[f"row{k + 1}"][2], v[f"row{k + 1}"][6])
        assert abs(row[0] - want[0]) <= 1e-5 * abs(want[0]) and row[1] == want[1], \
            f"fix ave/time row {k + 1}: {row}, the array's {want}"
    assert out[1] == out[2], f"1 rank {out[1]} vs 2 ranks {out[2]}"
    return (f"rows {v['row1'][2]:.6g} and {v['row2'][2]:.6g} N (-m g: {-ma * G:.6g}, "
            f"{-mb * G:.6g}), third 0; vector = sum, compute = -vector, fix ave/time's rows, "
            f"1 = 2 ranks, bitwise")


SQUARE = """solid square
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 -0.05 0
vertex 0.05 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0.05 0.05 0
vertex -0.05 0.05 0
endloop
endfacet
endsolid square
"""


def case_mesh_row_torque_about_its_origin():
    """An STL mesh's row: a sphere resting on a square shifted by origin 0.1 0 0 gives the
    weight and the torque about the shift (the mesh's origin), one contact."""
    deck = TWO.replace("fix w all wall/pkd file three.walls",
                       "fix w all wall/pkd stl square.stl origin 0.1 0 0.01").replace(
                           " f_w[2][3]", "")
    h = tau(mass(RB)) / 50.0
    deck = deck.format(ax=0.12, ay=0.01, az=0.01 + RA * 1.01, bx=0.08, by=-0.03,
                       bz=0.01 + RB * 1.01, da=2 * RA, db=2 * RB, rho=DENSITY, kn=KN, g=G, h=h,
                       steps=int(0.2 / h)) + print_rows("w", 1, "wa", atoms=(1, 2))
    v = values(pkdtest.run(deck, "wall_output/mesh_torque", files={"square.stl": SQUARE}), "")
    ma, mb = mass(RA), mass(RB)
    origin = (0.1, 0.0)
    torque = (-((0.01 - origin[1]) * ma + (-0.03 - origin[1]) * mb) * G,
              ((0.12 - origin[0]) * ma + (0.08 - origin[0]) * mb) * G, 0.0)
    want = (0.0, 0.0, -(ma + mb) * G) + torque + (2.0,)
    for k, (got, w) in enumerate(zip(v["row1"], want)):
        assert abs(got - w) <= 1e-9 * mb * G * 0.1, f"row1[{k + 1}]: {got!r}, expected {w!r}"
    assert v["vec"] == v["row1"]
    assert v["sum_wa"][0] == 2.0 and v["atom1_wa"][3] > 0 and v["atom2_wa"][3] > 0
    return f"torque {v['row1'][3]:.6g} {v['row1'][4]:.6g} (expected {torque[0]:.6g} {torque[1]:.6g})"


# --- 2. a bed against two walls and a mesh, 1 and 2 ranks, restart --------------------------
R = 0.005
SILO = """wall type plane origin 0 0 0 orient 0 0 1
wall type cylinder-finite origin 0 0 0.03 orient 0 0 1 radius 0.04 length 0.06
"""
# a roof mesh of 2 facets at z = 0.0095 over x < 0, moving up: the spheres under it are
# pressed between it and the floor
ROOF = """solid roof
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0.0095
vertex 0 -0.05 0.0095
vertex 0 0.05 0.0095
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0.0095
vertex 0 0.05 0.0095
vertex -0.05 0.05 0.0095
endloop
endfacet
endsolid roof
"""
BED_HEAD = pkdtest.SPHERES_HEAD + """processors * 1 1
region box block -0.05 0.05 -0.05 0.05 -0.01 0.05
create_box 1 box
"""
BED_FIXES = """pair_style ssdem
pair_coeff * * kn {kn} en 0.5 et 0.5 mus 0.5 mur 0.05 mut 0.05
fix w all wall/pkd file silo.walls
fix m all wall/pkd stl roof.stl velocity 0 0 0.01
fix g all gravity {g} vector 0 0 -1
variable push_x atom 0.02*x/sqrt(x*x+y*y)
variable push_y atom 0.02*y/sqrt(x*x+y*y)
fix push all addforce v_push_x v_push_y 0
fix 1 all nve/sphere
compute wa all wall/pkd/atom w
compute ma all wall/pkd/atom m
compute sum_wa all reduce sum c_wa[1] c_wa[2] c_wa[3] c_wa[4]
compute sum_ma all reduce sum c_ma[1] c_ma[2] c_ma[3] c_ma[4]
thermo_style custom step f_w[1][3] f_w[2][1] f_m[1][3] c_sum_wa[4] c_sum_ma[4]
thermo 100
timestep {h:.17g}
"""


def bed_atoms():
    """16 spheres on a ring near the silo wall (no pair contacts: they move alone), on the
    floor, those at x < 0 also under the roof, thrown outwards and pushed outwards (fix
    addforce, more than their weight): they hit the silo, bounce and come back to it."""
    lines = []
    for k in range(16):
        phi = 2 * math.pi * (k + 0.3) / 16
        x, y = 0.034 * math.cos(phi), 0.034 * math.sin(phi)
        lines.append(f"create_atoms 1 single {x:.17g} {y:.17g} {R:.17g}")
    lines.append(f"set group all diameter {2 * R} density {DENSITY}")
    lines.append("variable vx atom 0.3*x/0.03\nvariable vy atom 0.3*y/0.03\n"
                 "velocity all set v_vx v_vy 0")
    return "\n".join(lines) + "\n"


def bed_output():
    return print_rows("w", 2, "wa") + print_rows("m", 1, "ma").replace("PKD row", "PKD mrow") \
        .replace("PKD vec", "PKD mvec")


def bed_run(name, nprocs, body):
    h = tau(mass(R)) / 50.0
    files = {"silo.walls": SILO, "roof.stl": ROOF}
    deck = BED_HEAD + bed_atoms() + \
        BED_FIXES.format(kn=KN, g=G, h=h) + body
    return pkdtest.run(deck, f"wall_output/{name}", nprocs=nprocs, files=files)


BED_STEPS, BED_SPLIT = 2000, 800


def largest_difference(a, b):
    assert a.keys() == b.keys(), f"{sorted(a)} vs {sorted(b)}"
    return max(abs(x - y) for k in a for x, y in zip(a[k], b[k]))


def check_bed(v):
    for fix, rows, comp in (("", ("row1", "row2"), "sum_wa"), ("m", ("mrow1",), "sum_ma")):
        vec = v[f"{fix}vec"]
        total = [sum(v[r][k] for r in rows) for k in range(7)]
        assert vec == total, f"{fix}vector {vec} is not the rows' sum {total}"
        scale = max(abs(f) for f in vec[:3])
        for k in range(3):
            assert abs(v[comp][k + 1] + vec[k]) <= 1e-12 * scale, \
                f"{comp}[{k + 2}] {v[comp][k + 1]!r} vs -vector {-vec[k]!r}"
        assert v[comp][0] == vec[6], f"{comp} contacts {v[comp][0]} vs {vec[6]}"


def case_bed_ranks_and_restart():
    """Rows, vector and compute at the end of the bed's run: the rows sum to the vector, the
    compute to minus its force; the same on 2 ranks and after a restart in the middle."""
    body = f"run {BED_STEPS}\n" + bed_output()
    runs = {n: values(bed_run(f"bed_{n}", n, body), "") for n in (1, 2)}
    # the walls were touched: the floor, the silo's side, the roof
    one = runs[1]
    assert one["row1"][6] > 0 and one["row2"][6] > 0, f"rows {one['row1']}, {one['row2']}"
    for v in runs.values():
        check_bed(v)
    half = bed_run("bed_half", 1, f"run {BED_SPLIT}\nwrite_restart half.restart\n")
    data = (half.workdir / "half.restart").read_bytes()

    def continued(name, n, rename=False):
        work = WORKDIR / name
        work.mkdir(parents=True, exist_ok=True)
        (work / "half.restart").write_bytes(data)
        h = tau(mass(R)) / 50.0
        deck = (pkdtest.SPHERES_HEAD + "processors * 1 1\nread_restart half.restart\n"
                + BED_FIXES.format(kn=KN, g=G, h=h) + f"run {BED_STEPS - BED_SPLIT}\n"
                + bed_output())
        if rename:
            # the walls' histories left in the file (fix IDs it does not know): the springs
            # start afresh
            for a, b in (("fix w all", "fix w2 all"), ("fix m all", "fix m2 all"),
                         ("f_w[", "f_w2["), ("f_m[", "f_m2["), ("wall/pkd/atom w\n",
                         "wall/pkd/atom w2\n"), ("wall/pkd/atom m\n", "wall/pkd/atom m2\n")):
                deck = deck.replace(a, b)
        r = pkdtest.run(deck, f"wall_output/{name}", nprocs=n,
                        files={"silo.walls": SILO, "roof.stl": ROOF})
        return values(r, "")

    restarted = {n: continued(f"bed_restart_{n}", n) for n in (1, 2)}
    for v in restarted.values():
        check_bed(v)
    fresh = continued("bed_restart_fresh", 1, rename=True)
    scale = max(abs(f) for f in one["vec"][:6])
    d_ranks = largest_difference(runs[1], runs[2]) / scale
    d_restart = max(largest_difference(runs[1], restarted[n]) for n in (1, 2)) / scale
    d_fresh = largest_difference(runs[1], fresh) / scale
    assert d_ranks < 1e-10, f"1 vs 2 ranks: {d_ranks:.3g} of the largest value"
    assert d_restart < 1e-10, f"restart vs unbroken: {d_restart:.3g} of the largest value"
    assert d_fresh > 1e-6, f"a restart without the walls' histories differs by only {d_fresh:.3g}"
    return (f"contacts {one['row1'][6]:.0f} floor, {one['row2'][6]:.0f} silo, "
            f"{one['mrow1'][6]:.0f} roof; 1 vs 2 ranks {d_ranks:.1e}, restart {d_restart:.1e}, "
            f"restart without the histories {d_fresh:.1e} (of the largest value)")


# --- 3. vtk -------------------------------------------------------------------------------
V = (0.01, -0.02, 0.03)
ALL_WALLS = f"""wall type plane origin 0 0 -0.09 orient 0 0.3 1
wall type disk origin 0 0 0.05 orient 0 0 1 radius 0.03 hole-radius 0.01 velocity {V[0]} {V[1]} {V[2]}
wall type rectangle origin -0.05 -0.05 -0.05 vertex1 0.04 0 0 vertex2 0 0.03 0.01 ang-speed 2
wall type triangle origin 0.05 0.05 -0.05 vertex1 0.02 0 0 vertex2 0 0.03 0.01
wall type cylinder-infinite origin 0 0 0 orient 1 0 0 radius 0.07 ang-speed 3
wall type cylinder-finite origin 0 0 0 orient 0 1 1 radius 0.02 length 0.04 taper 0.3
wall type shell origin 0.02 -0.02 0 orient 1 0 0 radius 0.03 open-angle 120 osc-ampl 0.005 osc-freq 10
"""
VTK_DECK = pkdtest.SPHERES_HEAD + """region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 1 box
create_atoms 1 single 0.08 0.08 0.08
set atom 1 diameter 0.02 density 2500
pair_style ssdem
pair_coeff * * kn 1e4
fix w all wall/pkd file all.walls vtk 50 walls.*.vtk
fix m all wall/pkd stl roof.stl velocity {vx} {vy} {vz} vtk 100 roof.vtk
fix 1 all nve/sphere
timestep 1e-4
run 200
"""


def read_vtk(path):
    """A legacy VTK POLYDATA file (ASCII) -> (points, triangles, wall per triangle)."""
    words = path.read_text().split("\n", 2)
    assert words[0] == "# vtk DataFile Version 3.0", f"{path}: header {words[0]!r}"
    tokens = words[2].split()
    assert tokens[:3] == ["ASCII", "DATASET", "POLYDATA"], f"{path}: {tokens[:3]}"
    assert tokens[3] == "POINTS" and tokens[5] == "double", tokens[3:6]
    n = int(tokens[4])
    k = 6
    points = [tuple(float(t) for t in tokens[k + 3 * i:k + 3 * i + 3]) for i in range(n)]
    k += 3 * n
    assert tokens[k] == "POLYGONS", tokens[k]
    ntri, size = int(tokens[k + 1]), int(tokens[k + 2])
    assert size == 4 * ntri
    k += 3
    triangles = []
    for _ in range(ntri):
        assert tokens[k] == "3"
        triangles.append(tuple(int(t) for t in tokens[k + 1:k + 4]))
        k += 4
    assert all(0 <= i < n for tri in triangles for i in tri), "an index beyond the points"
    assert tokens[k:k + 2] == ["CELL_DATA", str(ntri)], tokens[k:k + 2]
    assert tokens[k + 2:k + 8] == ["SCALARS", "wall", "int", "1", "LOOKUP_TABLE", "default"]
    walls = [int(t) for t in tokens[k + 8:k + 8 + ntri]]
    assert len(walls) == ntri and len(tokens) == k + 8 + ntri, f"{path}: trailing data"
    return points, triangles, walls


def unit(v):
    return pkdtest.scale(1.0 / pkdtest.norm(v), v)


def off_wall(spec, p, t):
    """Distance of p from the wall of `spec` (a dict of the wall file's keywords) at time t,
    as far as the tessellation promises (vertices on the surface, within its bounds)."""
    o = spec["origin"]
    if "velocity" in spec:
        o = pkdtest.add(o, pkdtest.scale(t, spec["velocity"]))
    if "osc-ampl" in spec:
        o = pkdtest.add(o, (0, 0, spec["osc-ampl"][0] * math.sin(2 * math.pi *
                                                                 spec["osc-freq"][0] * t)))
    d = pkdtest.sub(p, o)
    kind = spec["type"]
    if kind in ("rectangle", "triangle"):
        n = unit(pkdtest.cross(spec["vertex1"], spec["vertex2"]))
        # the edges turn about n: the plane's normal stays; the point's distance from the
        # corner stays at most the diagonal
        return abs(pkdtest.dot(d, n)) + max(0.0, pkdtest.norm(d) - pkdtest.norm(
            pkdtest.add(spec["vertex1"], spec["vertex2"])) - 1e-15)
    n = unit(spec.get("orient", (0, 0, 1)))
    axial = pkdtest.dot(d, n)
    radial = pkdtest.norm(pkdtest.sub(d, pkdtest.scale(axial, n)))
    if kind == "plane":
        return abs(axial)
    if kind == "disk":
        r = spec["radius"][0]
        hole = spec.get("hole-radius", [0])[0]
        return abs(axial) + max(0.0, radial - r, hole - radial)
    if kind == "cylinder-infinite":
        return abs(radial - spec["radius"][0])
    if kind == "cylinder-finite":
        L, r, T = spec["length"][0], spec["radius"][0], spec.get("taper", [0])[0]
        return abs(radial - r * (1 - T * 2 * axial / L)) + max(0.0, abs(axial) - L / 2)
    if kind == "shell":
        r = spec["radius"][0]
        half = math.radians(spec["open-angle"][0]) / 2
        cos = axial / pkdtest.norm(d)
        return abs(pkdtest.norm(d) - r) + max(0.0, cos - math.cos(half) - 1e-15)
    raise AssertionError(kind)


def parse_walls(text):
    walls = []
    for line in text.splitlines():
        words = line.split()
        spec = {"type": words[2]}
        k = 3
        while k < len(words):
            key, vals = words[k], []
            k += 1
            while k < len(words) and re.match(r"^-?[\d.]", words[k]):
                vals.append(float(words[k]))
                k += 1
            spec[key] = tuple(vals) if len(vals) == 3 else vals
        walls.append(spec)
    return walls


def case_vtk_walls_on_their_surfaces_and_moving():
    """Every type of wall, written at steps 0, 50, ..., 200; the mesh at 0, 100, 200 into one
    file (the last): the points lie on their walls, the moving disk and mesh moved by v t."""
    files = {"all.walls": ALL_WALLS, "roof.stl": ROOF}
    deck = VTK_DECK.format(vx=V[0], vy=V[1], vz=V[2])
    runs = {n: pkdtest.run(deck, f"wall_output/vtk_{n}", nprocs=n, files=files) for n in (1, 2)}
    work = runs[1].workdir
    steps = sorted(int(p.name.split(".")[1]) for p in work.glob("walls.*.vtk"))
    assert steps == [0, 50, 100, 150, 200], f"files at steps {steps}"
    specs = parse_walls(ALL_WALLS)
    worst = 0.0
    frames = {}
    for step in steps:
        points, triangles, walls = read_vtk(work / f"walls.{step}.vtk")
        frames[step] = (points, triangles, walls)
        assert sorted(set(walls)) == list(range(1, len(specs) + 1)), f"walls {sorted(set(walls))}"
        t = step * 1e-4
        for tri, w in zip(triangles, walls):
            for i in tri:
                worst = max(worst, off_wall(specs[w - 1], points[i], t))
        text = (work / f"walls.{step}.vtk").read_text()
        assert text == (runs[2].workdir / f"walls.{step}.vtk").read_text(), \
            f"walls.{step}.vtk differs on 2 ranks"
    assert worst < 1e-15 * 100, f"a point {worst:.3g} off its wall"
    # the disk (wall 2) moved by v t: its points in the same order
    p0, tri0, w0 = frames[0]
    p1, tri1, w1 = frames[200]
    disk0 = sorted({i for tri, w in zip(tri0, w0) if w == 2 for i in tri})
    disk1 = sorted({i for tri, w in zip(tri1, w1) if w == 2 for i in tri})
    moved = [pkdtest.sub(p1[j], p0[i]) for i, j in zip(disk0, disk1)]
    want = pkdtest.scale(200 * 1e-4, V)
    err = max(pkdtest.norm(pkdtest.sub(m, want)) for m in moved)
    assert err < 1e-15 * 10, f"the disk moved {moved[0]}, expected {want} (error {err:.3g})"
    # the mesh: one file, overwritten (no '*'), at step 200 at its shifted place
    points, triangles, walls = read_vtk(work / "roof.vtk")
    assert len(triangles) == 2 and walls == [1, 1] and len(points) == 4
    mesh0 = [(-0.05, -0.05, 0.0095), (0, -0.05, 0.0095), (0, 0.05, 0.0095),
             (-0.05, 0.05, 0.0095)]
    for p in points:
        shifted = pkdtest.sub(p, want)
        assert min(pkdtest.norm(pkdtest.sub(shifted, q)) for q in mesh0) < 1e-15, \
            f"mesh point {p} is not a vertex moved by {want}"
    assert "at step 200" in (work / "roof.vtk").read_text().splitlines()[1]
    return (f"{len(steps)} frames of {len(specs)} walls, {len(frames[0][1])} triangles; "
            f"points within {worst:.1e} of their walls; the disk and mesh moved by v t "
            f"(error {err:.1e}); 2 ranks wrote the same files")


# --- 4. smooth-angle -----------------------------------------------------------------------
CREASE = """solid crease
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0 -0.05 0
vertex 0 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex -0.05 -0.05 0
vertex 0 0.05 0
vertex -0.05 0.05 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 -0.05 0
vertex {x} -0.05 {z}
vertex {x} 0.05 {z}
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 -0.05 0
vertex {x} 0.05 {z}
vertex 0 0.05 0
endloop
endfacet
endsolid crease
"""
CREASE_DECK = pkdtest.SPHERES_HEAD + """region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 1 box
create_atoms 1 single {cx:.17g} 0 {cz:.17g}
set atom 1 diameter 0.02 density 2500
pair_style ssdem
pair_coeff * * kn 1e4
fix w all wall/pkd stl crease.stl {opts}
fix 1 all nve/sphere
timestep 1e-5
run 0
print "PKD contacts $(f_w[7])"
"""


def case_smooth_angle_keyword():
    """A concave crease of 40 degrees (the second half of the floor tilted up by 40): a
    sphere on its bisector touching both halves 5% deep has 2 contacts at the default 30
    degrees and smooth-angle 39, 1 at smooth-angle 45 (one patch: the deepest only)."""
    a = math.radians(40)
    stl = CREASE.format(x=0.05 * math.cos(a), z=0.05 * math.sin(a))
    # on the bisector of the crease, at distance 0.95 R from both faces
    d = 0.0095
    bis = (math.pi - a) / 2    # angle between the floor and the bisector, inside the crease
    dist = d / math.sin(bis)   # from the crease line along the bisector
    # the bisector: between (-1, 0) (along the floor, away from the crease) and the tilted
    # face's direction (cos a, sin a)
    bx, bz = (-1 + math.cos(a)), math.sin(a)
    nb = math.hypot(bx, bz)
    cx, cz = dist * bx / nb, dist * bz / nb
    got = {}
    for opts, n in (("", 1), ("smooth-angle 39", 1), ("smooth-angle 45", 1),
                    ("smooth-angle 45", 2)):
        r = pkdtest.run(CREASE_DECK.format(cx=cx, cz=cz, opts=opts),
                        f"wall_output/crease_{opts.replace(' ', '_') or 'default'}_{n}",
                        nprocs=n, files={"crease.stl": stl})
        got[f"{opts or 'default'} ({n} rank{'s' if n > 1 else ''})"] = r["contacts"]
    assert list(got.values()) == [2.0, 2.0, 1.0, 1.0], got
    return f"contacts: {got}"


# --- 5. bad input --------------------------------------------------------------------------
BAD = pkdtest.SPHERES_HEAD + """region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 1 box
create_atoms 1 single 0 0 0.05
set atom 1 diameter 0.02 density 2500
pair_style ssdem
pair_coeff * * kn 1e4
fix g all gravity 9.81 vector 0 0 -1
{extra}
fix 1 all nve/sphere
timestep 1e-5
run 0
"""


def case_bad_input_fails():
    plane = "fix w all wall/pkd plane origin 0 0 0 orient 0 0 1"
    stl = "fix w all wall/pkd stl roof.stl"
    cases = [
        ("vtk_zero", f"{plane} vtk 0 w.vtk", ["vtk", "0"]),
        ("vtk_not_number", f"{plane} vtk ten w.vtk", ["vtk", "ten"]),
        ("vtk_fraction", f"{plane} vtk 2.5 w.vtk", ["vtk", "2.5"]),
        ("vtk_no_file", f"{plane} vtk 10", ["vtk", "FILE"]),
        ("vtk_unwritable", f"{plane} vtk 10 no/such/dir/w.*.vtk", ["vtk", "no/such/dir/w.0.vtk"]),
        ("wall_unknown_keyword_lists_vtk", f"{plane} vtkk 10 w.vtk", ["vtkk", "vtk N FILE"]),
        ("stl_unknown_keyword_lists_vtk", f"{stl} vtkk 10 w.vtk", ["vtkk", "vtk N FILE"]),
        ("smooth_angle_90", f"{stl} smooth-angle 90", ["smooth-angle", "90"]),
        ("smooth_angle_negative", f"{stl} smooth-angle -1", ["smooth-angle", "-1"]),
        ("smooth_angle_not_number", f"{stl} smooth-angle flat", ["flat"]),
        ("smooth_angle_no_value", f"{stl} smooth-angle", ["smooth-angle"]),
        ("compute_no_fix", f"{plane}\ncompute a all wall/pkd/atom nofix",
         ["wall/pkd/atom", "FIX-ID", "nofix"]),
        ("compute_not_wall", f"{plane}\ncompute a all wall/pkd/atom g",
         ["wall/pkd/atom", "FIX-ID", "g", "gravity"]),
        ("compute_no_argument", f"{plane}\ncompute a all wall/pkd/atom", ["wall/pkd/atom"]),
        ("compute_two_arguments", f"{plane}\ncompute a all wall/pkd/atom w w",
         ["wall/pkd/atom"]),
        ("compute_fix_deleted", f"{plane}\ncompute a all wall/pkd/atom w\nunfix w",
         ["wall/pkd/atom", "w"]),
    ]
    full = [(name, BAD.format(extra=extra), expected) for name, extra, expected in cases]
    for name, _, _ in full:
        work = WORKDIR / "bad" / name
        work.mkdir(parents=True, exist_ok=True)
        (work / "roof.stl").write_text(ROOF)
    n = pkdtest.malformed_decks_fail(full, "wall_output/bad")
    # on 2 ranks: rank 0's ERROR (it alone writes the files) ends the job
    problems = []
    for name, extra, expected in (cases[4], cases[12]):
        r = pkdtest.run(BAD.format(extra=extra), f"wall_output/bad/{name}", nprocs=2,
                        check=False)
        problem = pkdtest.malformed_input_problem(name + "_2ranks", r, None, expected)
        if problem:
            problems.append(problem)
    assert not problems, "\n".join(problems)
    return f"{n} ERRORs on 1 rank, 2 on 2 ranks"


if __name__ == "__main__":
    pkdtest.main([case_rows_per_wall, case_mesh_row_torque_about_its_origin,
                  case_bed_ranks_and_restart,
                  case_vtk_walls_on_their_surfaces_and_moving, case_smooth_angle_keyword,
                  case_bad_input_fails])
