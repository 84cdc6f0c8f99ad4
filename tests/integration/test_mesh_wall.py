"""fix wall/pkd stl as one mesh wall: a flat STL mesh must be the plane.

A sphere resting on a flat square of two facets has the plane's rest overlap m g / kn on the
diagonal, on a vertex and inside a facet (each facet an independent triangle, as before, gave
half of it on the diagonal: both facets pushed); a 4 x 4 grid of 32 facets the same on a vertex
shared by 6 facets; a head-on bounce has the plane's restitution with one contact; a sphere
sliding and rolling across facets, edges and vertices follows the plane's trajectory (no
vertical kick, its tangential spring carried from facet to facet); a bed of spheres doing so is
the same on 1 and 2 ranks (contact slots migrate) and through a restart file.
"""

import math

import numpy as np

import pkdtest
import test_wall_physics as wp

R, KN, G = wp.R, wp.KN, wp.G
MESH_DIR = pkdtest.WORK / "mesh_wall"
HALF = 0.05    # the meshes span [-HALF, HALF]^2 in z = 0


def grid_stl(n, name):
    """An n x n grid of squares over [-HALF, HALF]^2, each split along its (-,-)-(+,+) diagonal
    (inner vertices shared by 6 facets), as an ASCII STL file; returns its path."""
    return rectangle_stl(n, n, (-HALF, -HALF), (HALF, HALF), name)


def rectangle_stl(nx, ny, lo, hi, name):
    """A grid of nx x ny rectangles over [lo, hi] in z = 0, each split along its (-,-)-(+,+)
    diagonal, as an ASCII STL file; returns its path."""
    hx, hy = (hi[0] - lo[0]) / nx, (hi[1] - lo[1]) / ny
    out = [f"solid {name}"]
    for i in range(nx):
        for j in range(ny):
            x0, y0 = lo[0] + i * hx, lo[1] + j * hy
            a, b, c, d = (x0, y0), (x0 + hx, y0), (x0 + hx, y0 + hy), (x0, y0 + hy)
            for tri in ((a, b, c), (a, c, d)):
                out += ["facet normal 0 0 1", "outer loop"]
                out += [f"vertex {p[0]:.17g} {p[1]:.17g} 0" for p in tri]
                out += ["endloop", "endfacet"]
    out.append(f"endsolid {name}")
    MESH_DIR.mkdir(parents=True, exist_ok=True)
    path = MESH_DIR / f"{name}.stl"
    path.write_text("\n".join(out) + "\n")
    return path


PLANE = "plane origin 0 0 0 orient 0 0 1"


def square():
    return f"stl {grid_stl(1, 'square')}"


def grid4():
    return f"stl {grid_stl(4, 'grid4')}"


def rest_overlap():
    return wp.mass() * G / KN


def case_rest_overlap_is_the_planes():
    """A sphere dropped from 0.1 R above the mesh comes to rest (en 0.5, 0.25 s, 80 contact
    times) at the plane's overlap m g / kn, at each spot, with one contact."""
    x0 = rest_overlap()
    spots = {"inside_facet": ("square", (0.02, -0.02)), "diagonal": ("square", (0.01, 0.01)),
             "square_corner_vertex": ("square", (-HALF, -HALF)),
             "vertex_of_6_facets": ("grid4", (0.0, 0.0)),
             "grid_inside_facet": ("grid4", (0.013, 0.031))}
    notes = []
    plane_z = {}
    for key, (mesh, xy) in spots.items():
        wall = square() if mesh == "square" else grid4()
        runs = {}
        for kind, w in (("mesh", wall), ("plane", PLANE)):
            if kind == "plane" and xy in plane_z:
                continue
            tr = wp.one_sphere(f"mesh_rest_{key}_{kind}", w, (xy[0], xy[1], 1.1 * R),
                               gravity=(0, 0, -1), duration=0.25, every=20)
            runs[kind] = tr
        if "plane" in runs:
            plane_z[xy] = runs["plane"]["x"][:, 2]
        tr = runs["mesh"]
        overlap = R - tr["x"][-1, 2]
        assert tr["nc"].max() == 1, f"{key}: {tr['nc'].max():g} contacts at once"
        pkdtest.assert_close(overlap, x0, 1e-6, f"{key}: rest overlap vs m g / kn")
        dz = float(np.max(np.abs(tr["x"][:, 2] - plane_z[xy])))
        assert dz < 1e-12, f"{key}: z differs from the plane's by up to {dz:.3g} m"
        notes.append(f"{key} {overlap:.6g} m (|z - plane| <= {dz:.1e})")
    return f"m g/kn = {x0:.6g} m: " + ", ".join(notes)


def case_restitution_is_the_planes():
    """Head-on bounces (en 0.5) on the diagonal, a vertex of 6 facets and inside a facet: one
    contact, the plane's restitution to 1e-9 and a rebound along the normal."""
    e_plane, _ = wp.bounce("mesh_bounce_plane", PLANE, (0.01, 0.01, 0), (0, 0, 1))
    notes = [f"plane {e_plane:.9f}"]
    for key, wall, point in (("diagonal", square(), (0.01, 0.01, 0)),
                             ("vertex_of_6", grid4(), (0.0, 0.0, 0)),
                             ("inside", square(), (0.02, -0.02, 0))):
        e, derr = wp.bounce(f"mesh_bounce_{key}", wall, point, (0, 0, 1))
        assert abs(e - e_plane) < 1e-9, f"{key}: restitution {e!r} vs the plane's {e_plane!r}"
        assert derr < 1e-9, f"{key}: rebound off the normal by {derr:.2e}"
        notes.append(f"{key} {e:.9f}")
    return ", ".join(notes)


def case_slide_across_edges_is_the_planes():
    """A sphere at its rest overlap, launched at 0.5 m/s with mu_s 0.5 (it slides, then rolls):
    along a grid line (through edges and vertices) and across facets and diagonals. Its whole
    trajectory (position, velocity, spin) is the plane's: no vertical kick at an edge, and the
    tangential spring carried from facet to facet (one contact all along)."""
    x0 = rest_overlap()
    notes = []
    for key, start, vel in (("grid_line", (-0.04, -0.025), (0.5, 0, 0)),
                            ("across_facets", (-0.04, -0.031), (0.45, 0.21, 0))):
        runs = {}
        for kind, w in (("mesh", grid4()), ("plane", PLANE)):
            runs[kind] = wp.one_sphere(f"mesh_slide_{key}_{kind}", w,
                                       (start[0], start[1], R - x0), vel=vel, mus=0.5,
                                       gravity=(0, 0, -1), duration=0.12)
        m, p = runs["mesh"], runs["plane"]
        assert m["nc"].min() == 1 and m["nc"].max() == 1, f"{key}: not one contact all along"
        travelled = float(np.linalg.norm(m["x"][-1, :2] - m["x"][0, :2]))
        assert travelled > 0.04, f"{key}: travelled only {travelled:.3g} m"
        dx = float(np.max(np.abs(m["x"] - p["x"])))
        dv = float(np.max(np.abs(m["v"] - p["v"])))
        dw = float(np.max(np.abs(m["w"] - p["w"])))
        kick = float(np.max(np.abs(m["v"][:, 2])))
        assert dx < 1e-12 and dv < 1e-10 and dw < 1e-8, \
            f"{key}: differs from the plane by {dx:.3g} m, {dv:.3g} m/s, {dw:.3g} rad/s"
        assert kick < 1e-9, f"{key}: vertical speed up to {kick:.3g} m/s"
        notes.append(f"{key}: {travelled * 100:.1f} cm, |x - plane| {dx:.1e} m, |v - plane| "
                     f"{dv:.1e} m/s, |w - plane| {dw:.1e} rad/s, |vz| <= {kick:.1e} m/s")
    return "; ".join(notes)


def case_oblique_impact_across_the_diagonal():
    """An oblique impact (0.25 m/s along x, 0.3 m/s down, mu_s 1: the contact sticks, its
    tangential spring loads and unloads) whose contact point crosses the square's diagonal half
    way through the contact: the rebound (velocity and spin) is the plane's, so the spring went
    on from one facet's contact to the other's."""
    runs = {}
    for kind, w in (("mesh", square()), ("plane", PLANE)):
        runs[kind] = wp.one_sphere(f"mesh_oblique_{kind}", w, (-1.13e-3, 0.0, 1.1 * R),
                                   vel=(0.25, 0, -0.3), mus=1.0, duration=0.012)
    m, p = runs["mesh"], runs["plane"]
    touching = m["nc"] > 0
    assert m["nc"].max() == 1 and m["nc"][-1] == 0, "not one contact, or still touching"
    x_first, x_last = m["x"][touching][0, 0], m["x"][touching][-1, 0]
    assert x_first < -1.5e-4 and x_last > 1.5e-4, \
        f"the contact did not cross the diagonal well inside: x {x_first:.3g} to {x_last:.3g}"
    dv = float(np.max(np.abs(m["v"][-1] - p["v"][-1])))
    dw = float(np.max(np.abs(m["w"][-1] - p["w"][-1])))
    assert dv < 1e-12 and dw < 1e-9, \
        f"rebound differs from the plane's by {dv:.3g} m/s, {dw:.3g} rad/s"
    return (f"contact from x = {x_first * 1e3:.2f} to {x_last * 1e3:.2f} mm; rebound v "
            f"{m['v'][-1][0]:.6f} {m['v'][-1][2]:.6f} m/s, spin {m['w'][-1][1]:.4f} rad/s; |v - "
            f"plane| {dv:.1e} m/s, |w - plane| {dw:.1e} rad/s")


# --- a bed of spheres rolling across the mesh: 1 vs 2 ranks, restart ------------------------
BED_HEAD = pkdtest.SPHERES_HEAD + "processors * 1 1\n"    # 2 ranks: split at x = 0
BED = BED_HEAD + """region box block -0.06 0.06 -0.06 0.06 -0.02 0.08
create_box 1 box
{atoms}
set group all diameter {d:.17g} density {rho:.17g}
velocity all set 0.25 0.09 -0.3 sum no units box
pair_style ssdem
pair_coeff * * kn {kn:.17g} kt {kt:.17g} en 0.5 et 0.5 mus 1.0 mur 0 mut 0
neighbor 0.002 bin
{fixes}
timestep {h:.17g}
thermo 0
{body}"""
BED_FIXES = """fix w all wall/pkd {wall}
fix g all gravity 9.81 vector 0 0 -1
fix 1 all nve/sphere"""
BED_RESTART = BED_HEAD + """read_restart half.restart
neighbor 0.002 bin
{fixes}
timestep {h:.17g}
thermo 0
run {n}
{dump}"""
DUMP = ("write_dump all custom {name}.dump id x y z vx vy vz omegax omegay omegaz modify sort id "
        "format float %.17g\n")
BED_STEPS = 2000
BED_SPLIT = 75    # in the first impact (steps 50 to 100), its tangential springs loaded
KEYS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")


BED_XY = [(x + 0.003 * j, y) for x in (-0.045, -0.02, 0.005)
          for j, y in enumerate((-0.04, -0.01, 0.02))]


def bed_atoms():
    """9 spheres 3 R apart (no pair contacts: they all move alike), 0.1 R above the mesh, thrown
    down and sideways: they bounce and then roll; some cross x = 0, the rank boundary on 2
    ranks, while in contact."""
    z = 1.1 * R
    return "\n".join(f"create_atoms 1 single {x:.17g} {y:.17g} {z:.17g}" for x, y in BED_XY)


def bed_deck(wall, body):
    h = wp.tau_wall(0.5) / 50.0
    return BED.format(atoms=bed_atoms(), d=2 * R, rho=wp.DENSITY, kn=KN, kt=2.0 / 7.0 * KN,
                      fixes=BED_FIXES.format(wall=wall), h=h, body=body)


def max_diff(a, b):
    assert a.keys() == b.keys(), "atom sets differ"
    return max(abs(a[i][k] - b[i][k]) for i in a for k in KEYS)


def case_bed_ranks_and_restart():
    """The bed on the 32-facet mesh for BED_STEPS steps: the plane's result, the same on 2 ranks
    (processors 2 1 1: spheres cross the rank boundary in contact, their slots migrate), and a
    restart in their first impact (the slots read back from the file) the same as the unbroken
    run; one without the slots (the fix under another ID) must differ."""
    h = wp.tau_wall(0.5) / 50.0
    full_body = f"run {BED_STEPS}\n" + DUMP.format(name="final")
    runs = {}
    for key, wall, np_ in (("plane", PLANE, 1), ("mesh1", grid4(), 1), ("mesh2", grid4(), 2)):
        deck = bed_deck(wall, full_body)
        runs[key] = pkdtest.read_atoms(pkdtest.run(deck, f"mesh_bed_{key}", nprocs=np_).workdir
                                       / "final.dump")
    moved = min(math.hypot(runs["mesh1"][i]["x"] - BED_XY[i - 1][0],
                           runs["mesh1"][i]["y"] - BED_XY[i - 1][1]) for i in runs["mesh1"])
    crossed = sum(BED_XY[i - 1][0] < 0.0 < runs["mesh1"][i]["x"] for i in runs["mesh1"])
    d_plane = max_diff(runs["mesh1"], runs["plane"])
    d_ranks = max_diff(runs["mesh1"], runs["mesh2"])
    # restart in the first impact, the tangential springs loaded (mu_s 1: they stick): a first
    # part, write_restart, a new process reads it and runs the rest
    half = pkdtest.run(bed_deck(grid4(), f"run {BED_SPLIT}\nwrite_restart half.restart\n"),
                       "mesh_bed_half")
    second_dir = pkdtest.WORK / "mesh_bed_restart"
    second_dir.mkdir(parents=True, exist_ok=True)
    (second_dir / "half.restart").write_bytes((half.workdir / "half.restart").read_bytes())
    second = pkdtest.run(BED_RESTART.format(fixes=BED_FIXES.format(wall=grid4()), h=h,
                                            n=BED_STEPS - BED_SPLIT,
                                            dump=DUMP.format(name="final")),
                         "mesh_bed_restart")
    assert "All restart file peratom fix info was re-assigned" in second.output, \
        "LAMMPS did not re-assign the wall's per-atom contact slots from the restart file"
    d_restart = max_diff(runs["mesh1"], pkdtest.read_atoms(second.workdir / "final.dump"))
    # sensitivity: the restart without the slots (the fix under another ID, a fresh history)
    fresh_dir = pkdtest.WORK / "mesh_bed_restart_fresh"
    fresh_dir.mkdir(parents=True, exist_ok=True)
    (fresh_dir / "half.restart").write_bytes((half.workdir / "half.restart").read_bytes())
    fresh = pkdtest.run(BED_RESTART.format(fixes=BED_FIXES.format(wall=grid4()).replace(
                            "fix w all", "fix w_new all"), h=h, n=BED_STEPS - BED_SPLIT,
                            dump=DUMP.format(name="final")), "mesh_bed_restart_fresh")
    d_fresh = max_diff(runs["mesh1"], pkdtest.read_atoms(fresh.workdir / "final.dump"))
    assert moved > 0.02, f"a sphere moved only {moved:.3g} m"
    assert crossed >= 3, f"only {crossed} spheres crossed x = 0, the rank boundary"
    assert d_plane < 1e-10, f"mesh vs plane: {d_plane:.3g}"
    assert d_ranks < 1e-10, f"1 vs 2 ranks: {d_ranks:.3g}"
    assert d_restart < 1e-10, f"restart vs unbroken run: {d_restart:.3g}"
    assert d_fresh > 1e3 * max(d_restart, 1e-13), \
        f"a restart without the wall's slots differs by only {d_fresh:.3g}: the test cannot tell"
    return (f"each sphere moved >= {moved * 100:.1f} cm, {crossed} crossed x = 0; max "
            f"|difference| (x, v, omega): mesh vs plane "
            f"{d_plane:.1e}, 1 vs 2 ranks {d_ranks:.1e}, restart {d_restart:.1e}; restart with a "
            f"fresh history {d_fresh:.1e}")


COST = pkdtest.SPHERES_HEAD + """region box block -0.01 0.29 -0.01 0.29 -0.02 0.05
create_box 1 box
{atoms}
set group all diameter {d:.17g} density {rho:.17g}
pair_style ssdem
pair_coeff * * kn {kn:.17g} kt {kt:.17g} en 0.5 et 0.5 mus 0.5 mur 0 mut 0
neighbor 0.002 bin
fix w all wall/pkd {wall}
fix g all gravity 9.81 vector 0 0 -1
fix 1 all nve/sphere
timestep {h:.17g}
thermo 0
run 200
print "PKD contacts $(f_w[7])"
run {steps}
print "PKD contacts_end $(f_w[7])"
"""


def case_cost_10000_vs_100_facets():
    """196 spheres resting on a flat square mesh of 98 and of 10,082 facets of the same size
    (4 cm squares, 7 x 7 and 71 x 71 of them: the same contacts, one each, and the same facets
    near each sphere): the large mesh's time per step is within 2x of the small one's (the best
    of 3 runs each): each step searches the mesh's grid, not its facets."""
    h = wp.tau_wall(0.5) / 50.0
    walls = {"plane": PLANE}
    for n in (7, 71):
        stl = MESH_DIR / f"cost{n}.stl"
        h_cell = 0.04
        out = ["solid cost"]
        for i in range(n):
            for j in range(n):
                x0, y0 = i * h_cell, j * h_cell
                a, b = (x0, y0), (x0 + h_cell, y0)
                c, d = (x0 + h_cell, y0 + h_cell), (x0, y0 + h_cell)
                for tri in ((a, b, c), (a, c, d)):
                    out += ["facet normal 0 0 1", "outer loop"]
                    out += [f"vertex {p[0]:.17g} {p[1]:.17g} 0" for p in tri]
                    out += ["endloop", "endfacet"]
        out.append("endsolid cost")
        MESH_DIR.mkdir(parents=True, exist_ok=True)
        stl.write_text("\n".join(out) + "\n")
        walls[n] = f"stl {stl}"
    atoms = "\n".join(f"create_atoms 1 single {0.01 + 0.02 * i:.17g} {0.01 + 0.02 * j:.17g} "
                      f"{R - rest_overlap():.17g}" for i in range(14) for j in range(14))
    times, contacts = {key: math.inf for key in walls}, {}
    for k in range(3):    # interleaved, so that the machine's load falls on all alike
        for key, wall in walls.items():
            deck = COST.format(atoms=atoms, d=2 * R, rho=wp.DENSITY, kn=KN, kt=2.0 / 7.0 * KN,
                               h=h, wall=wall, steps=2000)
            res = pkdtest.run(deck, f"mesh_cost_{key}_{k}")
            loops = [float(line.split()[3]) for line in res.output.splitlines()
                     if line.startswith("Loop time of")]
            times[key] = min(times[key], loops[-1] / 2000)
            contacts[key] = (res["contacts"], res["contacts_end"])
    assert all(c == (196.0, 196.0) for c in contacts.values()), f"contacts: {contacts}"
    ratio = times[71] / times[7]
    assert ratio < 2.0, f"10,082 facets cost {ratio:.2f}x per step of 98 facets"
    return (f"196 spheres, one contact each: {times[7] * 1e6:.1f} us/step on 98 facets, "
            f"{times[71] * 1e6:.1f} us/step on 10,082 facets: {ratio:.2f}x (a plane: "
            f"{times['plane'] * 1e6:.1f} us/step)")


def case_too_many_contacts_fails():
    """A sphere far larger than a mesh's facets, pressed into a concave pocket, touches more
    faces than a mesh's contact slots: an ERROR naming the atom and the mesh."""
    # a pyramid pit of 8 steep facets (adjacent normals 40 degrees apart: not one smooth
    # patch) around the origin; a sphere on its axis touches all 8, 3% of R deep
    out = ["solid pit"]
    ring = [(0.05 * math.cos(k * math.pi / 4), 0.05 * math.sin(k * math.pi / 4), 0.1)
            for k in range(8)]
    for k in range(8):
        out += ["facet normal 0 0 1", "outer loop", "vertex 0 0 0"]
        out += [f"vertex {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}" for p in (ring[k], ring[(k + 1) % 8])]
        out += ["endloop", "endfacet"]
    out.append("endsolid pit")
    MESH_DIR.mkdir(parents=True, exist_ok=True)
    (MESH_DIR / "pit.stl").write_text("\n".join(out) + "\n")
    n = np.cross(ring[0], ring[1])
    cos_tilt = abs(n[2]) / np.linalg.norm(n)
    z = 0.97 * R / cos_tilt
    deck = wp.ONE.format(b=0.2, pos=f"0 0 {z:.17g}", d=2 * R, rho=wp.DENSITY, vel="0 0 0",
                         omega="0 0 0", pair_opts="", kn=KN, kt=KN, en=0.5, et=0.5, mus=0.0,
                         mur=0.0, skin=0.001, wall=f"stl {MESH_DIR / 'pit.stl'}", gravity="",
                         h=1e-5, every=1, steps=1)
    res = pkdtest.run(deck, "mesh_too_many_contacts", check=False)
    assert res.returncode != 0, "a sphere with 8 contacts on one mesh ran"
    text = res.output
    assert "ERROR" in text and "atom 1" in text and "mesh of 8 facets" in text and \
        "more than the 6 contacts" in text, text[-1500:]
    return "ERROR: " + next(line for line in text.splitlines() if "more than the" in line)[:160]


def case_spinning_mesh_is_the_spinning_rectangle():
    """A flat rectangle of 32 facets spinning (ang-speed 3 rad/s about z through its corner, and
    drifting at 2 cm/s) under a sphere that lands on it: the sphere is dragged round with it by
    friction, slides off its edge and falls, as on the analytic `rectangle` with the same
    motion: the same trajectory to round-off (a flat mesh is the plane; its spin the wall's).
    Without its spin the mesh leaves the sphere more than R elsewhere: the comparison sees the
    spin. The mesh's VTK frames hold its corners where the rectangle's are."""
    lx, ly, corner = 0.08, 0.04, (-0.04, -0.02)
    motion = "ang-speed 3 velocity 0.02 0 0"
    mesh_path = rectangle_stl(8, 2, (0, 0), (lx, ly), "spin_rect")
    walls = {"rectangle": (f"rectangle origin {corner[0]} {corner[1]} 0 vertex1 {lx} 0 0 "
                           f"vertex2 0 {ly} 0 {motion}"),
             "mesh": f"stl {mesh_path} origin {corner[0]} {corner[1]} 0 {motion}",
             "mesh_still": f"stl {mesh_path} origin {corner[0]} {corner[1]} 0 velocity 0.02 0 0"}
    runs = {}
    duration = 0.36    # it falls off at about 0.2 s and is still in the box at the end
    for kind, wall in walls.items():
        vtk = f" vtk 2000 {kind}.*.vtk" if kind != "mesh_still" else ""
        runs[kind] = wp.one_sphere(f"mesh_spin_{kind}", wall + vtk, (0.02, 0.0, 1.05 * R),
                                   gravity=(0, 0, -1), mus=0.5, duration=duration, every=20)
    a, b, c = runs["rectangle"], runs["mesh"], runs["mesh_still"]
    diff = float(np.max(np.abs(a["x"] - b["x"])))
    moved = float(np.max(np.hypot(a["x"][:, 0] - 0.02, a["x"][:, 1])))
    fell = float(a["x"][-1, 2])
    still = float(np.max(np.abs(a["x"] - c["x"])))
    assert moved > 0.5 * R, f"the sphere moved only {moved:.3g} m across the spinning rectangle"
    assert fell < -R, f"the sphere did not fall off the rectangle (z {fell:.3g} m)"
    assert diff < 1e-9 * R / 0.01, f"mesh vs rectangle: largest difference {diff:.3g} m"
    assert still > R, f"the mesh without spin left the sphere only {still:.3g} m elsewhere"
    # the VTK frames: the mesh's extreme points are the rectangle's corners, turned and moved
    import test_wall_output as wo
    frames = sorted((pkdtest.WORK / "mesh_spin_rectangle").glob("rectangle.*.vtk"))
    assert len(frames) >= 3, frames
    worst = 0.0
    for frame in frames[1:]:
        step = frame.name.split(".")[1]
        rect, _, _ = wo.read_vtk(frame)
        mesh, _, _ = wo.read_vtk(pkdtest.WORK / "mesh_spin_mesh" / f"mesh.{step}.vtk")
        for p in rect:
            worst = max(worst, min(math.dist(p, q) for q in mesh))
    assert worst < 1e-12, f"a corner of the rectangle is {worst:.3g} m from every mesh point"
    return (f"sphere dragged {moved * 100:.1f} cm and fell to z = {fell * 100:.1f} cm; mesh vs "
            f"rectangle {diff:.1e} m (without the mesh's spin {still * 100:.1f} cm); VTK corners "
            f"within {worst:.1e} m in {len(frames) - 1} frames")


def case_spinning_mesh_refused_by_hsdem():
    """fix hsdem sees a mesh's facets as triangle walls of their own: a spinning mesh in its
    walls keyword is an ERROR naming the fix and the ang-speed, not a silent wrong spin."""
    path = rectangle_stl(1, 1, (0, 0), (0.08, 0.04), "spin_rect_hard")
    deck = (f"units si\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"region box block -0.2 0.2 -0.2 0.2 -0.2 0.2\ncreate_box 1 box\n"
            f"create_atoms 1 single 0 0 0.05\nset atom 1 diameter 0.02 density 2500\n"
            f"fix w all wall/pkd stl {path} ang-speed 2\nfix h all hsdem walls w\n"
            f"fix 1 all nve/sphere\ntimestep 1e-4\nrun 10\n")
    res = pkdtest.run(deck, "mesh_spin_hsdem", check=False)
    text = res.error_text() or ""
    assert res.returncode != 0 and "ang-speed 2" in text and "fix wall/pkd w" in text, \
        res.output[-1500:]
    return "ERROR: " + text[:150]


if __name__ == "__main__":
    pkdtest.main([case_rest_overlap_is_the_planes, case_restitution_is_the_planes,
                  case_slide_across_edges_is_the_planes,
                  case_oblique_impact_across_the_diagonal, case_bed_ranks_and_restart,
                  case_cost_10000_vs_100_facets, case_too_many_contacts_fails,
                  case_spinning_mesh_is_the_spinning_rectangle,
                  case_spinning_mesh_refused_by_hsdem])
