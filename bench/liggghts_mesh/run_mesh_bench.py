"""STL mesh walls: pkddem's `fix wall/pkd stl` (LAMMPS, pair ssdem) against LIGGGHTS 3.8's
`fix mesh/surface` + `fix wall/gran model hooke/stiffness tangential history` (pair gran of the
same model), on the same meshes and the same spheres.

Meshes (ASCII STL, written here, read by both codes):
  plate   a flat square plate, 0.15 m across, an 80 x 80 grid of squares split along a diagonal:
          12,800 facets of 1.9 mm (the spheres are 2 mm: each touches a facet's interior, an
          edge or a vertex, as the lattice falls)
  trough  a horizontal cylinder (axis x), radius 0.05 m, length 0.13 m, 200 sides x 25 rings:
          10,000 facets (make_horn_stl.py's cylinder, turned), faceting error 6.2e-6 m
Spheres: monodisperse, d 2 mm, 2500 kg/m^3, a lattice of 60 x 60 (plate) or 60 x 50 (trough) at
a spacing of 2.1 mm (not touching), in gravity 9.81 m/s^2:
  plate_rest   3,600 spheres at rest at the plane's rest overlap m g / kn: a sphere that the mesh
               pushed with another stiffness (two facets counted at an edge or a vertex, or
               none) would move to another overlap, and be there at the end (the warm-up and
               timed steps are 8 contact-damping times); the overlap at the end is compared
               with m g / kn
  plate_slide  the same spheres at the rest overlap, thrown along x at 0.2 m/s: they slide, then
               roll across facets, edges and vertices
  trough_roll  3,000 spheres on the inside of the trough, up to 61 degrees from its bottom,
               released at rest: they roll down and collide near the bottom (a flowing case on a
               curved mesh)
Contact law, matched: Hooke normal spring kn 100 N/m and tangential spring kt = 2/7 kn, normal
and tangential dashpots from en = et = 0.5 (C = 2 zeta sqrt(k m_eff), zeta from e; m_eff = m at a
wall, m/2 between two spheres), Coulomb friction mus 0.5, no rolling or twisting friction. ssdem
takes kn kt en et mus; LIGGGHTS's hooke/stiffness takes kn, kt and dashpots: the pair's as
absolute C (gamman_abs, gammat_abs with absolute_damping on), the wall's as C / m (gamman,
gammat, mass-scaled, m_eff the sphere's mass), as bench/liggghts_bed does. A bounce of one sphere
on the plate (0.05 m/s, no gravity) checks the wall law: both must give en = 0.5.
h = 1e-5 s (the wall contact lasts about 100 steps), `neighbor 4e-4 bin`, `neigh_modify delay 0
every 1 check yes`, `newton off` in both, 1 MPI rank, fix nve/sphere.

Timed: --warmup (200) untimed steps, then --steps (1000) timed, --repeats (5) interleaved
repeats of every case and code; reported per case: the best and the median of the Loop time per
step, their ratio ours / LIGGGHTS, and the fixes' part (LAMMPS: Modify; LIGGGHTS: Other; both
hold the mesh wall, gravity and the integrator) beside the pair's.

    .venv/bin/python bench/liggghts_mesh/run_mesh_bench.py [--steps 1000] [--repeats 5]

Writes bench/results/liggghts_mesh.md; decks, meshes, data files and logs go to
tests/integration/work/liggghts/mesh/ (git-ignored).
"""

import argparse
import math
import os
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "integration"))
import pkdtest  # noqa: E402
import liggghts_engine as tl  # noqa: E402  (Open MPI environment, the decks' heads)

sys.path.insert(0, str(ROOT / "bench"))
from benchlib import (best_and_median, cpu_name, git_commit, loop_breakdown,  # noqa: E402
                      plugin_snapshot, run_on_own_core, run_timed, src_dirty, startup_idle)

sys.path.insert(0, str(ROOT / "examples" / "sampler"))
import make_horn_stl  # noqa: E402  (the cylinder's facets, the STL writer)

RESULTS = ROOT / "bench" / "results"
WORKDIR = tl.WORK / "mesh"
LMP, LMP_ENV = ROOT / "bin" / "lmp", None     # plugin_snapshot()'s, once main() has run
LIGGGHTS = Path("/usr/bin/liggghts")    # Debian's LIGGGHTS 3.8 (Open MPI), as it ships

D, RHO, G = 2.0e-3, 2500.0, 9.81
R = 0.5 * D
MASS = RHO * math.pi / 6.0 * D ** 3
KN, EN, ET, MUS = 100.0, 0.5, 0.5, 0.5
KT = 2.0 / 7.0 * KN
DT, SKIN = 1.0e-5, 4.0e-4
SPACING = 2.1e-3
PLATE_HALF, PLATE_CELLS = 0.075, 80
TROUGH_R, TROUGH_L, TROUGH_SIDES, TROUGH_RINGS = 0.05, 0.13, 200, 25
SLIDE_V = 0.2
CASES = ("plate_rest", "plate_slide", "trough_roll")
ENGINES = ("pkddem", "liggghts")


def rest_overlap():
    return MASS * G / KN


def dashpots():
    """C_n, C_t of a wall contact (m_eff = m) and of a pair (m_eff = m/2), N s/m."""
    zn, zt = pkdtest.damping_ratio(EN), pkdtest.damping_ratio(ET)
    wall = (2 * zn * math.sqrt(KN * MASS), 2 * zt * math.sqrt(KT * MASS))
    pair = (2 * zn * math.sqrt(KN * 0.5 * MASS), 2 * zt * math.sqrt(KT * 0.5 * MASS))
    return wall, pair


# ---------------------------------------------------------------------------------------------
# meshes and spheres

def plate_facets():
    h = 2 * PLATE_HALF / PLATE_CELLS
    for i in range(PLATE_CELLS):
        for j in range(PLATE_CELLS):
            x0, y0 = -PLATE_HALF + i * h, -PLATE_HALF + j * h
            a, b, c, d = (x0, y0, 0.0), (x0 + h, y0, 0.0), (x0 + h, y0 + h, 0.0), (x0, y0 + h, 0.0)
            yield a, b, c
            yield a, c, d


def trough_facets(rings=TROUGH_RINGS):
    # make_horn_stl's cylinder about z, turned to lie along x: (x, y, z) -> (z, x, y)
    for tri in make_horn_stl.horn_facets(TROUGH_R, TROUGH_L, TROUGH_SIDES, rings):
        yield tuple((p[2], p[0], p[1]) for p in tri)


def lattice(n):
    return [(k - 0.5 * (n - 1)) * SPACING for k in range(n)]


def spheres(case):
    """[(x, y, z, vx)] of a case's spheres."""
    if case.startswith("plate"):
        z = R - rest_overlap()
        vx = 0.0 if case == "plate_rest" else SLIDE_V
        return [(x, y, z, vx) for x in lattice(60) for y in lattice(60)]
    # on the trough's inside, clear of its facets (whose mid-lines are Rc cos(pi/sides) from the
    # axis), 60 along the axis x 50 around, up to 61 degrees from the bottom
    r = TROUGH_R * math.cos(math.pi / TROUGH_SIDES) - R - 1e-6
    dtheta = SPACING / r
    return [(x, r * math.sin(j * dtheta), -r * math.cos(j * dtheta), 0.0)
            for x in lattice(60) for j in range(-25, 25)]


BOXES = {"plate": (-0.08, 0.08, -0.08, 0.08, -0.01, 0.02),
         "trough": (-0.07, 0.07, -0.055, 0.055, -0.055, 0.055)}


def data_file(path, atoms, box, vz=0.0):
    lines = ["mesh bench spheres", "", f"{len(atoms)} atoms", "1 atom types", "",
             f"{box[0]!r} {box[1]!r} xlo xhi", f"{box[2]!r} {box[3]!r} ylo yhi",
             f"{box[4]!r} {box[5]!r} zlo zhi", "", "Atoms # sphere", ""]
    lines += [f"{k + 1} 1 {D!r} {RHO!r} {x!r} {y!r} {z!r}" for k, (x, y, z, _) in enumerate(atoms)]
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {vx!r} 0 {vz!r} 0 0 0" for k, (_, _, _, vx) in enumerate(atoms)]
    Path(path).write_text("\n".join(lines) + "\n")


# ---------------------------------------------------------------------------------------------
# decks

def wall_lines(engine, stl):
    if engine == "pkddem":
        return (f"pair_style ssdem\npair_coeff * * kn {KN!r} kt {KT!r} en {EN!r} et {ET!r} "
                f"mus {MUS!r}\nfix mesh all wall/pkd stl {stl}\n")
    (cn_w, ct_w), (cn_p, ct_p) = dashpots()
    # the pair's dashpots absolute (absolute_damping on), the wall's mass-scaled (C = m gamma)
    return (f"fix m1 all property/global kn peratomtypepair 1 {KN!r}\n"
            f"fix m2 all property/global kt peratomtypepair 1 {KT!r}\n"
            f"fix m3 all property/global gamman_abs peratomtypepair 1 {cn_p!r}\n"
            f"fix m4 all property/global gammat_abs peratomtypepair 1 {ct_p!r}\n"
            f"fix m5 all property/global gamman peratomtypepair 1 {cn_w / MASS!r}\n"
            f"fix m6 all property/global gammat peratomtypepair 1 {ct_w / MASS!r}\n"
            f"fix m7 all property/global coefficientFriction peratomtypepair 1 {MUS!r}\n"
            "pair_style gran model hooke/stiffness tangential history absolute_damping on\n"
            "pair_coeff * *\n"
            f"fix cad all mesh/surface file {stl} type 1\n"
            "fix mesh all wall/gran model hooke/stiffness tangential history mesh n_meshes 1 "
            "meshes cad\n")


def deck(engine, data, stl, warmup, steps, gravity=True):
    """One run: warm-up, then the timed steps; prints RESULT lines (the overlap under the
    spheres against z = 0, their kinetic energy, the atoms left)."""
    text = (tl.head("lammps" if engine == "pkddem" else "liggghts", "f f f") +
            f"read_data {data}\n" + wall_lines(engine, stl) +
            f"timestep {DT!r}\nneighbor {SKIN!r} bin\nneigh_modify delay 0 every 1 check yes\n")
    if gravity:
        text += f"fix grav all gravity {G!r} vector 0 0 -1\n"
    text += ("fix integrate all nve/sphere\ncompute ke all ke\n"
             f"variable ov_mean equal {R!r}-xcm(all,z)\n"
             f"variable ov_max equal {R!r}-bound(all,zmin)\n"
             f"variable ov_min equal {R!r}-bound(all,zmax)\n"
             "variable vz_mean equal vcm(all,z)\nvariable n equal atoms\n"
             "thermo_style custom step atoms c_ke v_ov_mean\nthermo_modify norm no\n"
             f"thermo {max(warmup, 1)}\nrun {warmup}\nthermo {steps}\nrun {steps}\n")
    for name in ("ov_mean", "ov_min", "ov_max", "vz_mean", "n"):
        text += f'print "RESULT {name} ${{{name}}}"\n'
    text += 'variable kef equal c_ke\nprint "RESULT ke ${kef}"\n'
    return text


def results(text):
    return {ln.split()[1]: float(ln.split()[2]) for ln in text.splitlines()
            if ln.startswith("RESULT ") and len(ln.split()) == 3}


def run_engine(engine, name, text, idle):
    WORKDIR.mkdir(parents=True, exist_ok=True)
    path = WORKDIR / f"in.{name}.{engine}"
    path.write_text(text)
    log = WORKDIR / f"log.{name}.{engine}"
    if engine == "pkddem":
        cmd = [str(LMP), "-in", path.name, "-log", log.name, "-screen", "none", "-nocite"]
        run_timed(cmd, WORKDIR, LMP_ENV)
        cpu = None
    else:
        # (no -screen none: LIGGGHTS 3.8's STL reader prints to the screen unchecked and
        # crashes without one)
        cmd = [str(LIGGGHTS), "-in", path.name, "-log", log.name]
        cpu = run_timed(cmd, WORKDIR, tl.liggghts_env(), idle)
    out = log.read_text()
    t = loop_breakdown(out)
    if cpu is not None:
        t["cpu"] = cpu
    t.update(results(out))
    # the fixes' part: LAMMPS's Modify, LIGGGHTS's Other (its breakdown has no Modify)
    t["fixes"] = t["modify"] if engine == "pkddem" else t["other"]
    return t


# ---------------------------------------------------------------------------------------------

def law_check(idle):
    """One sphere onto the plate at 0.05 m/s, no gravity: the rebound's speed ratio (en)."""
    data = WORKDIR / "bounce.data"
    data_file(data, [(0.013, -0.021, R + 2e-5, 0.0)], BOXES["plate"], vz=-0.05)
    out = {}
    for engine in ENGINES:
        t = run_engine(engine, "bounce", deck(engine, data.name, "plate.stl", 0, 400,
                                              gravity=False), idle)
        out[engine] = t["vz_mean"] / 0.05
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=1000, help="timed steps per run")
    ap.add_argument("--warmup", type=int, default=200, help="untimed steps first")
    ap.add_argument("--repeats", type=int, default=5, help="interleaved repeats")
    ap.add_argument("--min-cpu", type=float, default=0.0,
                    help="a run below this %% CPU use is run again, once (0: never; the CPU "
                         "use of every run is reported)")
    ap.add_argument("--cases", nargs="+", default=list(CASES), choices=CASES)
    ap.add_argument("--trough-rings", type=int, default=TROUGH_RINGS,
                    help="rings of facets along the trough (25: facets 1.6 x 5.2 mm)")
    ap.add_argument("--out", type=Path, default=RESULTS / "liggghts_mesh.md")
    args = ap.parse_args()
    start = time.time()
    load0 = open("/proc/loadavg").read().split()[:3]
    WORKDIR.mkdir(parents=True, exist_ok=True)
    global LMP, LMP_ENV
    LMP, LMP_ENV, plugin = plugin_snapshot(ROOT, WORKDIR / "plugin")
    plugin["dirty"] = src_dirty(ROOT)
    print(f"plugin: a copy of build/pkddemplugin.so built {plugin['built']} UTC, md5 "
          f"{plugin['md5'][:12]}", flush=True)
    nfacets = {"plate": make_horn_stl.write_stl(WORKDIR / "plate.stl", plate_facets(), "plate"),
               "trough": make_horn_stl.write_stl(WORKDIR / "trough.stl",
                                                 trough_facets(args.trough_rings), "trough")}
    for case in args.cases:
        data_file(WORKDIR / f"{case}.data", spheres(case), BOXES[case.split("_")[0]])
    idle = startup_idle(LIGGGHTS, WORKDIR, tl.liggghts_env())
    law = law_check(idle)
    print(f"wall law check, en of a bounce: pkddem {law['pkddem']:.6f}, LIGGGHTS "
          f"{law['liggghts']:.6f} (asked {EN})", flush=True)
    raw = {(c, e): [] for c in args.cases for e in ENGINES}
    for rep in range(args.repeats):
        for case in args.cases:
            mesh = case.split("_")[0]
            for engine in ENGINES:
                text = deck(engine, f"{case}.data", f"{mesh}.stl", args.warmup, args.steps)

                def one():
                    return run_engine(engine, case, text, idle)

                def describe(t):
                    return (f"r{rep + 1} {case:12s} {engine:9s} {1e3 * t['loop'] / t['steps']:.3f}"
                            f" ms/step (fixes {1e3 * t['fixes'] / t['steps']:.3f}, pair "
                            f"{1e3 * t['pair'] / t['steps']:.3f})")
                raw[(case, engine)].append(run_on_own_core(one, args.min_cpu, describe, tries=2))
    load1 = open("/proc/loadavg").read().split()[:3]
    write_markdown(args, raw, law, nfacets, idle, load0, load1, time.time() - start, plugin)


def per_step(runs, what):
    return [1e3 * t[what] / t["steps"] for t in runs]


def write_markdown(args, raw, law, nfacets, idle, load0, load1, elapsed, plugin):
    path = args.out.resolve()
    commit = git_commit(ROOT)
    x0 = rest_overlap()
    L = ["# STL mesh walls: pkddem `fix wall/pkd stl` against LIGGGHTS 3.8 `fix mesh/surface` + "
         "`fix wall/gran` (bench/liggghts_mesh/run_mesh_bench.py)", "",
         f"{time.strftime('%Y-%m-%d %H:%M %Z')}, {cpu_name()}, 1 MPI rank, git {commit}"
         f"{' with uncommitted changes in src/' if plugin['dirty'] else ''} (the plugin built "
         f"{plugin['built']} UTC, md5 {plugin['md5'][:12]}; PKDDEM_BATCH_BUILD "
         f"{os.environ.get('PKDDEM_BATCH_BUILD', 'unset')}), "
         f"LIGGGHTS 3.8 (Debian, Open MPI; {LIGGGHTS.name}), load average {' '.join(load0)} "
         f"before and {' '.join(load1)} after ({elapsed / 60:.0f} min in all). "
         f"{args.warmup} warm-up and {args.steps} timed steps per run, h = {DT:g} s, "
         f"{args.repeats} interleaved repeats. Meshes: plate {nfacets['plate']} facets, trough "
         f"{nfacets['trough']} facets ({args.trough_rings} rings). Spheres d {D * 1e3:g} mm, "
         f"kn {KN:g} N/m, kt 2/7 kn, "
         f"en = et = {EN}, mus {MUS} (see the script's head for how each code is given them). "
         f"Options: {' '.join(sys.argv[1:]) or 'the defaults'}.",
         "",
         f"Wall law check (one bounce on the plate at 0.05 m/s, no gravity; en asked {EN}): "
         f"pkddem {law['pkddem']:.6f}, LIGGGHTS {law['liggghts']:.6f}.", "",
         "## Time per step (ms)", "",
         "| case | code | best | median | ratio ours/LIGGGHTS (best, median) | fixes, best | "
         "fixes, median | pair, median | CPU use (median) |",
         "|---|---|---|---|---|---|---|---|---|"]
    for case in args.cases:
        lig = best_and_median(per_step(raw[(case, "liggghts")], "loop"))
        for engine in ENGINES:
            runs = raw[(case, engine)]
            b, m = best_and_median(per_step(runs, "loop"))
            fb, fm = best_and_median(per_step(runs, "fixes"))
            _, pm = best_and_median(per_step(runs, "pair"))
            ratio = f"{b / lig[0]:.2f}, {m / lig[1]:.2f}" if engine == "pkddem" else ""
            cpu = statistics.median(t["cpu"] for t in runs)
            L.append(f"| {case} | {engine} | {b:.3f} | {m:.3f} | {ratio} | {fb:.3f} | {fm:.3f} | "
                     f"{pm:.3f} | {cpu:.0f}% |")
    L += ["", "fixes: LAMMPS's Modify (fix wall/pkd stl, gravity, nve/sphere, ssdem's state fix); "
          "LIGGGHTS's Other (fix wall/gran and its mesh, gravity, nve/sphere, the contact "
          "history fixes). The mesh wall is most of it in both; neither code reports it alone. "
          "CPU use: LAMMPS's `% CPU use` of the loop; LIGGGHTS's process CPU time over its wall "
          f"time less its idle start-up ({idle:.2f} s)"
          + (f"; a run below {args.min_cpu:g}% was run again once." if args.min_cpu > 0 else
             ": every run is kept, on cores shared with other jobs."), "",
          "## At the end of the timed steps", "",
          "| case | code | mean overlap (m) | min | max | mean / (m g / kn) | KE (J) | atoms |",
          "|---|---|---|---|---|---|---|---|"]
    for case in args.cases:
        for engine in ENGINES:
            t = raw[(case, engine)][-1]
            ov = (f"{t['ov_mean']:.6e} | {t['ov_min']:.6e} | {t['ov_max']:.6e} | "
                  f"{t['ov_mean'] / x0:.6f}" if case.startswith("plate") else "- | - | - | -")
            L.append(f"| {case} | {engine} | {ov} | {t['ke']:.4g} | {t['n']:.0f} |")
    L += ["", f"m g / kn = {x0:.6e} m. Overlap is R - z of the spheres' centres (the plate at "
          "z = 0), of the last repeat.", "",
          "## Every repeat (ms per step: loop / fixes, CPU use)", "",
          "| case | code | runs |", "|---|---|---|"]
    for (case, engine), runs in raw.items():
        L.append(f"| {case} | {engine} | " + "; ".join(
            f"{1e3 * t['loop'] / t['steps']:.3f} / {1e3 * t['fixes'] / t['steps']:.3f} "
            f"({t['cpu']:.0f}%)" for t in runs) + " |")
    path.write_text("\n".join(L) + "\n")
    print("\n".join(L))
    print(f"wrote {path.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
