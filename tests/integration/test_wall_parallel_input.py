"""fix wall/pkd: agreement with stock fix wall/gran, rank-count invariance, the restart round
trip, and malformed wall commands and files.

1. Stock agreement at `run 0`: equal spheres (zero spins, empty history, no sphere-sphere
   contact) overlapping a floor and the inside of a cylinder, some both (at the corner). With
       fix wall/gran hooke/history Kn Kt gamma_n gamma_t xmu 1 zplane 0 NULL / zcylinder Rc
       gamma_n = C_n / m, gamma_t = C_t / m   (stock damps walls with meff = the particle mass)
       C_n = 2 zeta(en) sqrt(kn m), C_t = 2 zeta(et) sqrt(kt m)   (ssdem, reduced mass = m)
   the per-atom forces of fix wall/pkd `plane` and `cylinder-infinite ... orient 0 0 1` equal
   the stock ones. Torques: stock's lever arm is the radius R, ssdem's R - overlap, so each
   contact's torque is stock's times (R - overlap)/R, exactly. The fix's global vector is the
   negated sum of the per-atom forces, the torque of those about the wall's origin, and the
   contact count.
2. MPI: a settled, frictional, damped bed of 264 spheres in a cylinder-infinite container on a
   plane floor, with tilted gravity, the container and the floor moving at speed 8 along x, so
   that the bed rides across the boundary between the two ranks. 1 rank vs 2 ranks: final
   positions, velocities and spins, and both fixes' global vectors, agree to round-off.
3. Restart round trip, 1 and 2 ranks: 2N steps vs N, write_restart, a new process that reads it,
   re-specifies the fixes with the same IDs, N steps. The walls' stuck frictional contacts
   carry part of the bed's weight (and the tilt), so their tangential springs matter: a restart
   that re-creates the wall fixes under other IDs (so their history is not restored) must end
   measurably elsewhere.
4. Malformed wall commands and wall files: each fails with returncode != 0 (not a signal), within
   60 s, with a LAMMPS ERROR line naming the offending keyword or value; valid controls run.
"""

import math
import random
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

_CACHE = {}


def cached(key, fn):
    if key not in _CACHE:
        _CACHE[key] = fn()
    return _CACHE[key]


read_dump = pkdtest.read_atoms


from pkdtest import add, cross, dot, norm, scale, sub, vec  # noqa: E402


# =============================================================================================
# 1. stock fix wall/gran hooke/history at run 0

KN, KT, EN, ET, MUS = 1.0e4, 3.0e3, 0.7, 0.5, 0.5
RAD = 0.5
MASS = math.pi / 6.0            # diameter 1, density 1: every sphere has the same mass
RC = 5.0                        # cylinder radius (stock zcylinder: axis = z axis)
DT0 = 1.0e-4
C_N = 2.0 * pkdtest.damping_ratio(EN) * math.sqrt(KN * MASS)
C_T = 2.0 * pkdtest.damping_ratio(ET) * math.sqrt(KT * MASS)

STOCK_HEAD = """\
units lj
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
read_data spheres.data
timestep {dt!r}
pair_style ssdem overlap/warn 0.2 overlap/error 0.5
pair_coeff * * kn {kn!r} kt {kt!r} en {en!r} et {et!r} mus {mus!r}
fix 1 all nve/sphere
"""

# the deck evaluates the forces three times at run 0 (which neither moves atoms nor ages any
# history): both walls, the floor alone, the cylinder alone
DUMP0 = ("write_dump all custom {name}.dump id x y z fx fy fz tqx tqy tqz "
         "modify format float %.17g\n")


def wall_lines(model):
    if model == "stock":
        gn, gt = C_N / MASS, C_T / MASS
        common = f"wall/gran hooke/history {KN!r} {KT!r} {gn!r} {gt!r} {MUS!r} 1"
        return (f"fix floor all {common} zplane 0.0 NULL\n",
                f"fix cyl all {common} zcylinder {RC!r}\n")
    return ("fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1\n",
            f"fix cyl all wall/pkd cylinder-infinite origin 0 0 0 orient 0 0 1 radius {RC!r}\n")


def report(fix):
    return "".join(f'print "PKD {fix}_{k} $(f_{fix}[{k}]:%.17g)"\n' for k in range(1, 8))


def stock_deck(model):
    floor, cyl = wall_lines(model)
    d = STOCK_HEAD.format(dt=DT0, kn=KN, kt=KT, en=EN, et=ET, mus=MUS)
    d += floor + cyl + "run 0\n" + DUMP0.format(name="both")
    if model == "pkd":
        d += report("floor") + report("cyl")
    d += "unfix cyl\nrun 0\n" + DUMP0.format(name="floor")
    d += "unfix floor\n" + cyl + "run 0\n" + DUMP0.format(name="cyl")
    return d


def stock_spheres():
    """Equal spheres, each overlapping the floor (z = R - d), the cylinder (distance from the
    axis RC - R + d) or both, with d in [0.01, 0.04] (2-8 % of R, clearly resolved lever-arm
    differences), random velocities up to 0.5 in each component and zero spins. No two spheres
    touch (checked), so each atom's force is its wall forces alone."""
    rng = random.Random(4711)
    atoms = []   # (x, y, z, kind)

    def d():
        return rng.uniform(0.01, 0.04)

    for i in range(-2, 3):
        for j in range(-2, 3):
            x, y = 1.6 * i + rng.uniform(-0.1, 0.1), 1.6 * j + rng.uniform(-0.1, 0.1)
            if math.hypot(x, y) < 3.4:
                atoms.append((x, y, RAD - d(), "floor"))
    for k in range(12):
        for z, off in ((3.0, 0.0), (4.6, 15.0)):
            phi = math.radians(30.0 * k + off + rng.uniform(-3, 3))
            r = RC - RAD + d()
            atoms.append((r * math.cos(phi), r * math.sin(phi), z, "cyl"))
    for k in range(6):
        phi = math.radians(10.0 + 60.0 * k)
        r = RC - RAD + d()
        atoms.append((r * math.cos(phi), r * math.sin(phi), RAD - d(), "corner"))
    for a in range(len(atoms)):
        for b in range(a):
            dist = norm(sub(atoms[a][:3], atoms[b][:3]))
            assert dist > 2 * RAD + 0.05, f"spheres {a + 1} and {b + 1} touch ({dist})"
    vel = [tuple(rng.uniform(-0.5, 0.5) for _ in range(3)) for _ in atoms]
    lines = ["spheres for test_wall_parallel_input: stock agreement", "",
             f"{len(atoms)} atoms", "1 atom types", "",
             "-6 6 xlo xhi", "-6 6 ylo yhi", "-1 7 zlo zhi", "", "Atoms # sphere", ""]
    lines += [f"{k + 1} 1 1.0 1.0 {x!r} {y!r} {z!r}" for k, (x, y, z, _) in enumerate(atoms)]
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {vx!r} {vy!r} {vz!r} 0 0 0" for k, (vx, vy, vz) in enumerate(vel)]
    return atoms, vel, "\n".join(lines) + "\n"


def wall_contact(x, wall):
    """(nearest wall point, unit normal from it to the centre, overlap) or None."""
    if wall == "floor":
        point, n, dist = (x[0], x[1], 0.0), (0.0, 0.0, 1.0), x[2]
    else:
        rxy = math.hypot(x[0], x[1])
        point = (RC * x[0] / rxy, RC * x[1] / rxy, x[2])
        n, dist = (-x[0] / rxy, -x[1] / rxy, 0.0), RC - rxy
    return (point, n, RAD - dist) if dist < RAD else None


def test_stock_forces_and_torques():
    atoms, vel, data = stock_spheres()
    dumps, runs = {}, {}
    for model in ("stock", "pkd"):
        r = pkdtest.run(stock_deck(model), f"wall_stock_{model}", files={"spheres.data": data})
        runs[model] = r
        dumps[model] = {w: read_dump(r.workdir / f"{w}.dump") for w in ("both", "floor", "cyl")}
    n_contacts = {"floor": 0, "cyl": 0}
    worst_f = worst_tq = worst_sup = worst_vec = 0.0
    min_ratio_gap = 1.0
    for wall in ("floor", "cyl"):
        st, pk = dumps["stock"][wall], dumps["pkd"][wall]
        fscale = max(norm(vec(row, "fx", "fy", "fz")) for row in st.values())
        fsum = (0.0, 0.0, 0.0)
        tsum = (0.0, 0.0, 0.0)
        tscale = 0.0
        for i, row in st.items():
            x = vec(row, "x", "y", "z")
            f_st, f_pk = vec(row, "fx", "fy", "fz"), vec(pk[i], "fx", "fy", "fz")
            tq_st, tq_pk = vec(row, "tqx", "tqy", "tqz"), vec(pk[i], "tqx", "tqy", "tqz")
            c = wall_contact(x, wall)
            if c is None:
                # no contact: both styles leave the atom alone (exactly)
                assert norm(f_st) == 0.0 and norm(f_pk) == 0.0, (wall, i, f_st, f_pk)
                continue
            n_contacts[wall] += 1
            point, n, overlap = c
            # the configuration is where the models coincide: the tangential force is below
            # the Coulomb limit (2x margin), so neither style slips
            fn = dot(f_st, n)
            ft = norm(sub(f_st, scale(fn, n)))
            assert fn > 0 and ft < 0.5 * MUS * fn, (f"{wall} atom {i}: |F_t| {ft:.4g} not well "
                                                    f"below mus F_n = {MUS * fn:.4g}")
            # Forces: 1e-10 of the largest wall force (the requirement). Both styles evaluate
            # kn d - C_n v_n and -C_t v_t for one contact with a different order of
            # operations: round-off ~1e-16 relative; a mapping error (m vs 2m, a missing
            # sqrt, the wrong zeta) is >= 1e-3.
            worst_f = max(worst_f, norm(sub(f_pk, f_st)) / fscale)
            # Torques: the stock lever arm is R, ssdem's R - overlap: ratio (R - overlap)/R
            # exactly, per contact; 1e-10 relative to that atom's own torque (one contact, so
            # no cancellation), while 1 - ratio is 2-8 % here (resolved 1e8 times).
            ratio = (RAD - overlap) / RAD
            min_ratio_gap = min(min_ratio_gap, 1.0 - ratio)
            worst_tq = max(worst_tq, norm(sub(tq_pk, scale(ratio, tq_st))) / norm(tq_st))
            fsum = add(fsum, f_pk)
            tsum = add(tsum, cross(point, scale(-1.0, f_pk)))
            tscale += norm(point) * norm(f_pk)
        # the fix's global vector (from the run with both walls: each fix reports its own)
        vals = runs["pkd"]
        for k in range(3):
            # 1e-10 of the summed force and torque magnitudes: a sum of ~20-30 contact
            # forces, in another order than here, round-off ~1e-15
            worst_vec = max(worst_vec, abs(vals[f"{wall}_{k + 1}"] + fsum[k]) /
                            sum(norm(vec(r_, "fx", "fy", "fz")) for r_ in pk.values()))
            worst_vec = max(worst_vec, abs(vals[f"{wall}_{k + 4}"] - tsum[k]) / tscale)
        assert vals[f"{wall}_7"] == n_contacts[wall], (wall, vals[f"{wall}_7"], n_contacts)
    assert n_contacts["floor"] >= 15 and n_contacts["cyl"] >= 25, n_contacts
    assert worst_f <= 1e-10, f"per-contact forces pkd vs stock: {worst_f:.3g} > 1e-10"
    assert worst_tq <= 1e-10, f"torque pkd / stock vs (R - overlap)/R: {worst_tq:.3g} > 1e-10"
    assert min_ratio_gap > 0.01, "lever-arm ratio too close to 1 to be a test"
    assert worst_vec <= 1e-10, f"global vector vs per-atom sums: {worst_vec:.3g}"
    # superposition: with both walls, each atom (the corner ones touch both) gets the sum of
    # the two single-wall evaluations, in both styles (round-off of one addition: 1e-10)
    worst_both = 0.0
    for model in ("stock", "pkd"):
        both, fl, cy = (dumps[model][w] for w in ("both", "floor", "cyl"))
        for key in (("fx", "fy", "fz"), ("tqx", "tqy", "tqz")):
            sc = max(norm(vec(r_, *key)) for r_ in both.values())
            for i in both:
                worst_both = max(worst_both, norm(sub(vec(both[i], *key),
                                                      add(vec(fl[i], *key), vec(cy[i], *key)))) / sc)
    assert worst_both <= 1e-10, f"two walls vs sum of single walls: {worst_both:.3g}"
    corners = sum(1 for a in atoms if a[3] == "corner")
    return (f"{n_contacts['floor']} floor and {n_contacts['cyl']} cylinder contacts "
            f"({corners} spheres touch both): forces {worst_f:.1e}, torque vs (R-d)/R ratio "
            f"{worst_tq:.1e} (1 - ratio >= {min_ratio_gap:.3f}), global vector {worst_vec:.1e}")


# =============================================================================================
# 2 + 3: the moving bed, 1 vs 2 ranks, restart

BED_V = 8.0                 # speed of the container, floor and bed along x
BED_DT = 2.0e-4             # tau = pi sqrt(m/kn)/sqrt(1-zeta^2) = 0.024 (wall, reduced mass m)
BED_N = 3000                # t = 0.6: the container moves from x = -2.5 to 2.3
BED_RC = 4.5

BED_HEAD = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
processors * 1 1
comm_modify vel yes
"""

BED_PAIR = """\
timestep {dt!r}
pair_style ssdem overlap/warn 0.05
pair_coeff * * kn 1e4 en 0.5 et {et!r} mus 0.5
neighbor 0.1 bin
neigh_modify delay 0 every 20 check no
"""

# the moving walls, in this order (their forces are added in this order); the cylinder takes its
# own friction coefficient, the floor the particles'
BED_FIXES = """\
fix 1 all nve/sphere
fix g all gravity 1.0 vector 0.3 0 -1
fix {floor} all wall/pkd plane origin 0 0 0 orient 0 0 1 velocity {v!r} 0 0
fix {cyl} all wall/pkd cylinder-infinite origin -2.5 0 0 orient 0 0 1 radius {rc!r} \
velocity {v!r} 0 0 mus 0.8
"""

# the settling run: static walls, the same tilted gravity; then the bed is given the walls'
# speed (units box: velocity's default units are lattice spacings)
BED_BUILD = BED_HEAD + """\
region box block -9 9 -5 5 -1 12
create_box 1 box
lattice sc $(1.0/1.05^3) origin 0.5 0.5 0.5
region fill cylinder z -2.5 0 3.9 0.3 6.6 units box
create_atoms 1 region fill
displace_atoms all random 0.02 0.02 0.02 8231 units box
set type 1 diameter 1.0
set type 1 density 1.0
velocity all create 0.05 5521 loop geom
""" + BED_PAIR + """\
fix 1 all nve/sphere
fix g all gravity 1.0 vector 0.3 0 -1
fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1
fix cyl all wall/pkd cylinder-infinite origin -2.5 0 0 orient 0 0 1 radius {rc!r} mus 0.8
run 40000
velocity all set {v!r} NULL NULL sum yes units box
write_data bed.data
"""

BED_TRACK = """\
compute pr all property/atom proc
compute cn all contact/atom
""" + pkdtest.computes_current("pr", "cn") + """\
run 0
write_dump all custom start.dump id c_pr c_cn modify format float %.17g
"""

BED_DUMP = ("write_dump all custom {name}.dump id x y z vx vy vz omegax omegay omegaz c_pr c_cn "
            "modify format float %.17g\n")

KEYS = ("x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz")


def bed_data():
    """Built once on one rank and written as a data file: create_atoms numbers atoms by rank."""
    def build():
        r = pkdtest.run(BED_BUILD.format(dt=BED_DT, rc=BED_RC, v=BED_V, et=0.5), "wall_bed_build")
        return r.workdir / "bed.data"
    return cached("bed", build)


def bed_reports(floor="floor", cyl="cyl"):
    return "".join(f'print "PKD {name}_{k} $(f_{fix}[{k}]:%.17g)"\n'
                   for name, fix in (("floor", floor), ("cyl", cyl)) for k in range(1, 8))


def bed_deck(body, atom_modify="atom_modify map array", et=0.5, final_dump=True):
    """The bed from the data file, the moving walls, the tracking computes and a run 0, then
    `body`, then the final dump (unless final_dump is False: LAMMPS 29 Sep 2021 cannot dump the
    tracking computes after a write_restart, whose init leaves them not current) and the walls'
    global vectors."""
    d = BED_HEAD.replace("atom_modify map array", atom_modify)
    d += f"read_data {bed_data()}\n" + BED_PAIR.format(dt=BED_DT, et=et)
    d += BED_FIXES.format(floor="floor", cyl="cyl", v=BED_V, rc=BED_RC) + BED_TRACK
    return d + body + (BED_DUMP.format(name="final") if final_dump else "") + bed_reports()


def max_diff(a, b, keys=KEYS):
    assert a.keys() == b.keys(), "atom sets differ"
    return max(abs(a[i][k] - b[i][k]) for i in a for k in keys)


# Tolerance of 1 vs 2 ranks and of the restart round trip, absolute, on positions (box units,
# sphere diameter 1, |x| up to 7), velocities (~8) and spins (~0.1). The two runs differ in the
# order in which contact forces are summed (rank boundaries; neighbor lists rebuilt at a
# restart), i.e. by ~1e-16 relative per step, grown over 3000 steps of a granular bed (chaotic:
# contacts open and close). Measured while writing this test (two builds of the plugin): 1 vs 2
# ranks 1.2e-13 (positions), 2.3e-12 (velocities), 6e-12..9.4e-12 (spins); a 1-rank run that only
# sorts its atoms differently (the control below, run each time) 1.7e-13, 5.3e-12,
# 7e-12..2.3e-11. BED_TOL = 1e-9 allows that growth to be 40x larger, and lies 2e7 below what
# losing one wall's contact history once does (check 3: 2e-2..6e-2).
BED_TOL = 1.0e-9


def bed_runs():
    def go():
        body = f"run {BED_N}\n"
        return {np_: pkdtest.run(bed_deck(body), f"wall_bed_{np_}rank", nprocs=np_)
                for np_ in (1, 2)}
    return cached("bed_runs", go)


def global_vector_diff(a, b):
    """max over both fixes and components of |a - b| / scale: forces on the scale of the bed's
    weight, torques on the weight times the bed's extent (~5); counts must be equal."""
    weight = 264 * MASS * math.hypot(1.0, 0.3)
    worst = 0.0
    for wall in ("floor", "cyl"):
        for k in range(1, 7):
            sc = weight if k <= 3 else 5.0 * weight
            worst = max(worst, abs(a[f"{wall}_{k}"] - b[f"{wall}_{k}"]) / sc)
        assert a[f"{wall}_7"] == b[f"{wall}_7"], (f"{wall}: {a[f'{wall}_7']} vs "
                                                  f"{b[f'{wall}_7']} contacts")
    return worst


def test_rank_count_invariance():
    runs = bed_runs()
    one, two = (read_dump(runs[n].workdir / "final.dump") for n in (1, 2))
    assert len(one) == 264, len(one)
    d = max_diff(one, two)
    # control: the same on 1 rank with atoms sorted every 20 steps on another bin size, so only
    # the summation order changes: round-off growth of this system, measured each time
    ctrl = pkdtest.run(bed_deck(f"run {BED_N}\n", "atom_modify map array sort 20 0.7"),
                       "wall_bed_1rank_sorted")
    d_ctrl = max_diff(one, read_dump(ctrl.workdir / "final.dump"))
    assert d_ctrl <= BED_TOL, f"summation order alone changes the bed by {d_ctrl:.3g}"
    assert d <= BED_TOL, f"1 vs 2 ranks: max |dx|,|dv|,|dw| = {d:.3g} > {BED_TOL:g}"
    # the global vectors: forces ~kn x position differences = 1e4 x 1e-9 at most; 1e-6 of the
    # weight (the sums themselves are in another order: ~1e-15)
    dv = global_vector_diff(runs[1], runs[2])
    assert dv <= 1e-6, f"1 vs 2 ranks: fix global vectors differ by {dv:.3g} of the weight"
    # the test is meaningful: the walls are loaded, and the bed crossed the rank boundary with
    # its wall contacts
    r2 = runs[2]
    assert r2["floor_7"] >= 30 and r2["cyl_7"] >= 30, (r2["floor_7"], r2["cyl_7"])
    start = read_dump(r2.workdir / "start.dump")
    moved = [i for i in start if start[i]["c_pr"] != two[i]["c_pr"]]
    # spheres touching a wall (floor: z < R; cylinder: distance from the moving axis > RC - R)
    # at the start and the end, that changed rank
    t_end = BED_N * BED_DT
    wall_movers = [i for i in moved if touches_wall(two[i], t_end)]
    assert len(moved) >= 100, f"only {len(moved)} spheres changed rank"
    assert len(wall_movers) >= 20, f"only {len(wall_movers)} spheres in wall contact changed rank"
    return (f"1 vs 2 ranks {d:.1e} (sorting-only control {d_ctrl:.1e}); global vectors "
            f"{dv:.1e}; {len(moved)} of 264 spheres changed rank, {len(wall_movers)} of them "
            f"touching a wall at the end; contacts floor {r2['floor_7']:.0f} cyl "
            f"{r2['cyl_7']:.0f}")


def touches_wall(row, t):
    x, y, z = row["x"], row["y"], row["z"]
    axis_x = -2.5 + BED_V * t
    return z < RAD or math.hypot(x - axis_x, y) > BED_RC - RAD


# ---------------------------------------------------------------------------------------------
# 3. restart

RESTART_READ = BED_HEAD + """\
read_restart half.restart
# neighbor settings are not stored in restart files: restate them
neighbor 0.1 bin
neigh_modify delay 0 every 20 check no
""" + BED_FIXES + """\
compute pr all property/atom proc
compute cn all contact/atom
""" + pkdtest.computes_current("pr", "cn") + f"run {BED_N // 2}\n" + BED_DUMP.format(name="final")


def restart_second(first, name, nprocs, floor="floor", cyl="cyl"):
    work = pkdtest.WORK / name
    work.mkdir(parents=True, exist_ok=True)
    (work / "half.restart").write_bytes((first.workdir / "half.restart").read_bytes())
    deck = RESTART_READ.format(floor=floor, cyl=cyl, v=BED_V, rc=BED_RC) + \
        bed_reports(floor, cyl)
    return pkdtest.run(deck, name, nprocs=nprocs)


def wall_file(count):
    """A wall file of `count` planes: the first under the sphere of RESTART_COUNT_DECK, the rest
    far below it."""
    return "".join(f"wall\ntype plane\norigin 0 0 {-k:g}\norient 0 0 1\n" for k in range(count))


RESTART_COUNT_DECK = """\
units si
atom_style sphere
comm_modify vel yes
boundary f f f
region box block -0.1 0.1 -0.1 0.1 -20 0.1
create_box 1 box
{atoms}
pair_style ssdem
pair_coeff * * kn 1e3 en 0.5 mus 0.5
fix walls all wall/pkd file {walls}
fix move all nve/sphere
timestep 1e-5
{run}
"""


def test_restart_with_another_wall_count_fails():
    """A restart file's wall histories read into a fix of as many walls as wrote them; into one
    of another count, an ERROR that gives both counts. Control: 9 walls read into 9 walls run."""
    files = {"nine.walls": wall_file(9), "eleven.walls": wall_file(11)}
    first = pkdtest.run(RESTART_COUNT_DECK.format(
        atoms="create_atoms 1 single 0 0 0.0045\nset atom 1 diameter 0.01 density 2500\n"
              "velocity all set 0.01 0 -0.01",
        walls="nine.walls", run="run 50\nwrite_restart nine.restart"),
        "wall_count_restart_a", files=files)
    restart = (first.workdir / "nine.restart").read_bytes()
    outcomes = {}
    for walls in ("nine.walls", "eleven.walls"):
        work = pkdtest.WORK / f"wall_count_restart_{walls.split('.')[0]}"
        work.mkdir(parents=True, exist_ok=True)
        (work / "nine.restart").write_bytes(restart)
        deck = RESTART_COUNT_DECK.replace("units si\natom_style sphere\n", "").replace(
            "region box block -0.1 0.1 -0.1 0.1 -20 0.1\ncreate_box 1 box\n", "").replace(
            "boundary f f f\n", "")
        outcomes[walls] = pkdtest.run("read_restart nine.restart\n" + deck.format(
            atoms="", walls=walls, run="run 10"), work.name, files=files, check=False)
    good, bad = outcomes["nine.walls"], outcomes["eleven.walls"]
    assert good.returncode == 0, f"9 walls into 9 failed:\n{good.output[-1500:]}"
    assert "All restart file peratom fix info was re-assigned" in good.output, good.output[-800:]
    assert bad.returncode != 0 and \
        "the restart file holds history for 9 walls, this fix has 11" in bad.output, (
            f"9 walls' histories read into 11 walls without the ERROR:\n{bad.output[-1500:]}")
    return "9 walls' histories read into 9 walls; into 11: the ERROR naming both counts"


def wall_slip_speeds(rows, t):
    """Tangential slip speeds of the wall contacts at time t: the sphere's surface velocity at
    its contact point relative to the wall's (both walls move at (BED_V, 0, 0)), for the floor
    and the cylinder."""
    axis_x = -2.5 + BED_V * t
    out = {"floor": [], "cyl": []}
    for r_ in rows.values():
        x, v = vec(r_, "x", "y", "z"), vec(r_, "vx", "vy", "vz")
        w = vec(r_, "omegax", "omegay", "omegaz")
        rxy = math.hypot(x[0] - axis_x, x[1])
        for wall, dist, n in (("floor", x[2], (0.0, 0.0, 1.0)),
                              ("cyl", BED_RC - rxy, (-(x[0] - axis_x) / rxy, -x[1] / rxy, 0.0))):
            if dist >= RAD:
                continue
            # contact point at -(R - overlap) n = -dist n from the centre
            u = sub(add(v, cross(w, scale(-dist, n))), (BED_V, 0.0, 0.0))
            out[wall].append(norm(sub(u, scale(dot(u, n), n))))
    return {k: sorted(v_) for k, v_ in out.items()}


def test_restart_round_trip():
    """For 1 and 2 ranks: the 2N-step run vs (a) run N; run N in one process and (b) run N,
    write_restart, a new process: read_restart (the pair style and its history come from the
    file), the same fixes with the same IDs (their per-atom wall history comes from the file),
    run N. Both must match the 2N-step run to BED_TOL; (b) must also match (a) to BED_TOL, both
    passing through a run's setup at step N. Sensitivity: (b) with one wall fix re-created under
    another ID, whose history LAMMPS then does not restore, must end >= 1e3 BED_TOL away."""
    n = BED_N // 2
    notes, failures = [], []
    firsts = {}
    for np_ in (1, 2):
        full = bed_runs()[np_]
        a = read_dump(full.workdir / "final.dump")
        brk = pkdtest.run(bed_deck(f"run {n}\nrun {n}\n"), f"wall_restart_break_{np_}",
                          nprocs=np_)
        b_brk = read_dump(brk.workdir / "final.dump")
        d_brk = max_diff(a, b_brk)
        first = pkdtest.run(bed_deck(f"run {n}\n" + BED_DUMP.format(name="half") +
                                     "write_restart half.restart\n", final_dump=False),
                            f"wall_restart_a_{np_}", nprocs=np_)
        firsts[np_] = first
        second = restart_second(first, f"wall_restart_b_{np_}", np_)
        b_rst = read_dump(second.workdir / "final.dump")
        d = max_diff(a, b_rst)
        d_rb = max_diff(b_brk, b_rst)
        dv = global_vector_diff(full, second)
        # BED_TOL, as for the rank count: the restarted run (and the run after a break)
        # rebuilds its neighbor lists at step N, and reads the atoms in another order, so it
        # sums forces in another order from there on: round-off grown over N steps
        notes.append(f"{np_} ranks: restart vs 2N run {d:.1e} (global vectors {dv:.1e}), run "
                     f"break vs 2N run {d_brk:.1e}, restart vs run break {d_rb:.1e}")
        if "All restart file peratom fix info was re-assigned" not in second.output:
            failures.append(f"{np_} ranks: LAMMPS did not re-assign all per-atom fix info of "
                            f"the restart file (the wall history)")
        if d_rb > BED_TOL:
            failures.append(f"{np_} ranks: the restart differs from a run break at the same "
                            f"step by {d_rb:.3g} > {BED_TOL:g}: the restart file does not carry "
                            f"the whole state")
        if d_brk > BED_TOL:
            failures.append(f"{np_} ranks: 'run {n}; run {n}' differs from 'run {2 * n}' by "
                            f"{d_brk:.3g} > {BED_TOL:g}: a run's setup does not repeat the last "
                            f"step's forces (so no restart can match the 2N run either)")
        if d > BED_TOL:
            failures.append(f"{np_} ranks: restart round trip differs from the 2N-step run by "
                            f"{d:.3g} > {BED_TOL:g}")
        if dv > 1e-6:
            failures.append(f"{np_} ranks: restart: global vectors differ by {dv:.3g}")
    if any("run's setup" in f for f in failures):
        failures.append(diagnose_setup())

    # the wall contacts at step N are loaded and stuck: their slip speeds are those of elastic
    # vibration of the springs (~ F_t/kt / tau ~ 1e-3), not of sliding (the bed moves at 8),
    # and the cylinder's friction carries part of the bed's weight (its normal is horizontal,
    # so its z force is friction only)
    first = firsts[1]
    slip = wall_slip_speeds(read_dump(first.workdir / "half.dump"), n * BED_DT)
    median = {k: v_[len(v_) // 2] for k, v_ in slip.items()}
    weight = 264 * MASS
    cyl_lift = -first["cyl_3"]     # what the particles exert on it is downwards
    assert len(slip["floor"]) >= 30 and len(slip["cyl"]) >= 30, {k: len(v_) for k, v_ in
                                                                  slip.items()}
    assert max(median.values()) < 0.01, f"wall contacts slide at step N: median slip {median}"
    # The bed leans on the cylinder under the tilted gravity, Janssen-like. How much its
    # friction carries, and even in which direction, is statically indeterminate: measured
    # +2.9%, +0.5% and -0.8% of the weight on three builds of the bed that differ only by
    # round-off in the settling run (from one bed, the builds agree to 1e-11). A frictionless
    # cylinder would carry nothing (round-off, ~1e-16), so 0.1% either way says that its
    # contacts hold tangential springs that the restart must carry.
    assert abs(cyl_lift) > 0.001 * weight, (f"the cylinder's friction carries only "
                                            f"{cyl_lift:.3g} of the weight {weight:.3g}")

    # sensitivity: the restart with one wall fix under another ID: LAMMPS does not give it the
    # history stored under the old ID, so its springs start from zero at step N
    ref = read_dump(pkdtest.WORK / "wall_restart_b_1" / "final.dump")
    for label, ids in (("floor", ("floor_new", "cyl")), ("cylinder", ("floor", "cyl_new"))):
        lost = restart_second(first, f"wall_restart_lost_{label}", 1, *ids)
        assert "Unused restart file peratom fix info" in lost.output, \
            f"{label} under a new ID: LAMMPS did not report the unused wall history"
        d_lost = max_diff(ref, read_dump(lost.workdir / "final.dump"))
        notes.append(f"{label} history not restored: {d_lost:.1e} from the restart")
        if d_lost < 1e3 * BED_TOL:
            failures.append(f"{label} wall re-created under a new ID (history lost) ends only "
                            f"{d_lost:.3g} from the restart: the test is not sensitive")
    notes.append(f"at N: median wall slip floor {median['floor']:.1e} cyl {median['cyl']:.1e};"
                 f" cylinder friction carries {cyl_lift / weight:.1%} of the weight")
    if failures:
        raise AssertionError("\n".join(failures + notes))
    return "; ".join(notes)


def diagnose_setup():
    """A run break that is not transparent: the same comparison (1 rank) without the
    tangential dashpot (et = 1 for particles and walls). The law caps a slipping contact's
    tangential force at mus F_n along the spring and stores the spring at kt |S| = mus F_n;
    a setup re-evaluates kt S + C_t u_t from it, which for a slipping contact whose u_t is not
    along S can lie below the cap, so the setup's force differs from the step's."""
    n = BED_N // 2
    full = pkdtest.run(bed_deck(f"run {2 * n}\n", et=1.0), "wall_restart_diag_full")
    brk = pkdtest.run(bed_deck(f"run {n}\nrun {n}\n", et=1.0), "wall_restart_diag_break")
    d = max_diff(read_dump(full.workdir / "final.dump"), read_dump(brk.workdir / "final.dump"))
    return (f"diagnosis: with et = 1 (no tangential dashpot) the run break differs by {d:.3g} "
            f"({'transparent' if d <= BED_TOL else 'still not transparent'}): the setup "
            f"re-evaluation of slipping contacts with a tangential dashpot does not reproduce "
            f"the capped force of the step (core/ssdem_contact.h ssdem_law, update_history = "
            f"false)")


# =============================================================================================
# 4. malformed input

BAD_TEMPLATE = """\
units lj
{atom_style}
atom_modify map array
comm_modify vel yes
boundary f f f
region box block -3 3 -3 3 -3 3
create_box 1 box
create_atoms 1 single 0.5 0.5 {z}
{atom_set}
timestep 1e-4
{pair}
fix 1 all {integrator}
{fix}
run 10
"""

BAD_BASE = {"atom_style": "atom_style sphere", "z": "0.45",
            "atom_set": "set type 1 diameter 1.0\nset type 1 density 1.0",
            "pair": "pair_style ssdem\npair_coeff * * kn 1e4 en 0.5 mus 0.5",
            "integrator": "nve/sphere",
            "fix": "fix w all wall/pkd plane origin 0 0 0 orient 0 0 1"}

PLANE = "fix w all wall/pkd plane origin 0 0 0 orient 0 0 1"

GOOD_WALLS = """\
# a floor and a ring, as on pkdgrav's slides
wall type plane
transparency 1
origin 0 0 0
orient 0 0 1

wall type disk
origin 0 0 2
orient 0 0 1
radius 1.5
hole-radius 0.5
"""

GOOD_STL = """\
solid square
  facet normal 0 0 1
    outer loop
      vertex -2 -2 0
      vertex 2 -2 0
      vertex 2 2 0
    endloop
  endfacet
  facet normal 0 0 1
    outer loop
      vertex -2 -2 0
      vertex 2 2 0
      vertex -2 2 0
    endloop
  endfacet
endsolid square
"""

FILES = {
    "good.walls": GOOD_WALLS,
    "good.stl": GOOD_STL,
    "stray_start.walls": "banana\nwall type plane origin 0 0 0 orient 0 0 1\n",
    "stray_inside.walls": "wall type plane\norigin 0 0 0\norient 0 0 1\nbanana\n",
    # the second block (line 6) has a negative radius
    "bad_block.walls": ("wall type plane\norigin 0 0 0\norient 0 0 1\n\n# a ring\n"
                        "wall type disk\norigin 0 0 2\norient 0 0 1\nradius -1\n"),
    "bad_value.walls": "wall type plane\norigin 0 0 zero\norient 0 0 1\n",
    "short.walls": "wall type plane\norigin 0 0 0\norient 0 0\n",
    "empty.walls": "# nothing but a comment\n",
    "junk.stl": "this is not a mesh at all\n",
    "twovertex.stl": ("solid bad\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                      "endloop\nendfacet\nendsolid bad\n"),
}


def fix(text):
    return {"fix": "fix w all wall/pkd " + text}


# (name, deck changes, substrings the ERROR message must contain (each, case-insensitive))
BAD_CASES = [
    ("no_type", {"fix": "fix w all wall/pkd"}, ["wall type"]),
    ("unknown_type", fix("sphere origin 0 0 0 radius 1"), ["sphere"]),
    ("unknown_keyword", fix("plane origin 0 0 0 orient 0 0 1 flavour 3"), ["flavour"]),
    ("missing_values", fix("plane origin 0 0"), ["origin"]),
    ("missing_value_at_end", fix("disk origin 0 0 0 orient 0 0 1 radius"), ["radius"]),
    ("non_numeric", fix("plane origin 0 0 abc orient 0 0 1"), ["abc"]),
    ("disk_no_radius", fix("disk origin 0 0 0 orient 0 0 1"), ["radius"]),
    ("hole_radius_equal_radius", fix("disk origin 0 0 0 orient 0 0 1 radius 1 hole-radius 1"),
     ["hole-radius"]),
    ("hole_radius_above_radius", fix("disk origin 0 0 0 orient 0 0 1 radius 1 hole-radius 2"),
     ["hole-radius"]),
    ("zero_orient", fix("plane origin 0 0 0 orient 0 0 0"), ["orient"]),
    ("rectangle_parallel_edges", fix("rectangle origin 0 0 0 vertex1 1 0 0 vertex2 2 0 0"),
     ["parallel"]),
    ("rectangle_not_perpendicular", fix("rectangle origin 0 0 0 vertex1 1 0 0 vertex2 1 1 0"),
     ["perpendicular"]),
    ("triangle_zero_edge", fix("triangle origin 0 0 0 vertex1 1 0 0 vertex2 0 0 0"),
     ["vertex"]),
    ("cylinder_finite_no_length", fix("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2"),
     ["length"]),
    ("cylinder_infinite_negative_radius",
     fix("cylinder-infinite origin 0 0 0 orient 0 0 1 radius -2"), ["radius"]),
    ("taper_out_of_range",
     fix("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 length 2 taper 1"), ["taper"]),
    ("taper_below_range",
     fix("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 length 2 taper -1.5"), ["taper"]),
    ("shell_open_angle_360", fix("shell origin 0 0 0 orient 0 0 1 radius 2 open-angle 360"),
     ["open-angle"]),
    ("shell_open_angle_negative",
     fix("shell origin 0 0 0 orient 0 0 1 radius 2 open-angle -10"), ["open-angle"]),
    ("osc_ampl_without_freq", fix("plane origin 0 0 0 orient 0 0 1 osc-ampl 0.1"),
     ["osc-freq"]),
    ("osc_vec_zero", fix("plane origin 0 0 0 orient 0 0 1 osc-ampl 0.1 osc-freq 2 osc-vec 0 0 0"),
     ["osc-vec"]),
    ("epsn_above_1", fix("plane origin 0 0 0 orient 0 0 1 epsn 1.5"), ["1.5"]),
    ("en_zero", fix("plane origin 0 0 0 orient 0 0 1 en 0"), ["en"]),
    ("k_n_negative", fix("plane origin 0 0 0 orient 0 0 1 k_n -5"), ["kn", "-5"]),
    ("mu_s_negative", fix("plane origin 0 0 0 orient 0 0 1 mu_s -0.1"), ["mus", "-0.1"]),
    ("material_nan", fix("plane origin 0 0 0 orient 0 0 1 kt nan"), ["nan"]),
    ("transparency_above_1", fix("plane origin 0 0 0 orient 0 0 1 transparency 2"),
     ["transparency"]),
    # wall files
    ("file_missing", fix("file nosuch.walls"), ["nosuch.walls"]),
    ("file_is_directory", fix("file walldir"), ["walldir"]),
    ("file_extra_argument", fix("file good.walls extra"), ["file"]),
    ("file_no_argument", fix("file"), ["file"]),
    ("file_empty", fix("file empty.walls"), ["empty.walls", "no walls"]),
    ("file_stray_word_first", fix("file stray_start.walls"),
     ["stray_start.walls:1", "banana"]),
    ("file_stray_word_in_block", fix("file stray_inside.walls"),  # the line of the word
     ["stray_inside.walls:4", "banana"]),
    ("file_block_error", fix("file bad_block.walls"), ["bad_block.walls:6", "radius"]),
    ("file_non_numeric", fix("file bad_value.walls"), ["bad_value.walls:2", "zero"]),
    ("file_missing_value", fix("file short.walls"), ["short.walls:3", "orient"]),
    # STL meshes
    ("stl_missing", fix("stl nosuch.stl"), ["nosuch.stl"]),
    ("stl_no_file", fix("stl"), ["stl"]),
    ("stl_junk", fix("stl junk.stl"), ["junk.stl"]),
    ("stl_two_vertex_facet", fix("stl twovertex.stl"), ["twovertex.stl", "vertices"]),
    ("stl_ang_speed_no_value", fix("stl good.stl ang-speed"), ["ang-speed"]),
    ("stl_orient_zero", fix("stl good.stl ang-speed 1.0 orient 0 0 0"), ["orient"]),
    ("stl_scale_zero", fix("stl good.stl scale 0"), ["scale"]),
    ("stl_origin_short", fix("stl good.stl origin 1 2"), ["origin"]),
    ("stl_unknown_keyword", fix("stl good.stl wobble 3"), ["wobble"]),
    # the rest of the deck
    ("no_pair_ssdem", {"pair": "pair_style zero 1.0\npair_coeff * *"}, ["ssdem"]),
    # (pair ssdem, initialised before the fixes, is the first to object; either names sphere)
    ("wrong_atom_style", {"atom_style": "atom_style atomic", "atom_set": "mass 1 1.0",
                          "integrator": "nve"}, ["sphere"]),
    ("overlap_beyond_error", {"z": "0.2"}, ["overlap"]),
]

# on 2 ranks: an error found on one rank only (error->one: the deep overlap of the atom there)
# must still end the job cleanly
BAD_MPI_CASES = [
    ("mpi_overlap_beyond_error", {"z": "0.2"}, ["overlap"]),
    ("mpi_file_block_error", fix("file bad_block.walls"), ["bad_block.walls:6"]),
    ("mpi_unknown_keyword", fix("plane origin 0 0 0 orient 0 0 1 flavour 3"), ["flavour"]),
]


def bad_deck(**changes):
    parts = dict(BAD_BASE)
    parts.update(changes)
    return BAD_TEMPLATE.format(**parts)


def run_bad(name, text, nprocs=1, timeout=60):
    workdir = pkdtest.WORK / "wall_bad_input" / name
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "walldir").mkdir(exist_ok=True)
    try:
        return pkdtest.run(text, f"wall_bad_input/{name}", nprocs=nprocs, timeout=timeout,
                           files=FILES, check=False), None
    except subprocess.TimeoutExpired:
        return None, f"hung (no exit within {timeout} s)"


def test_malformed_walls_fail_with_message():
    assert len(BAD_CASES) >= 15
    problems = []
    for nprocs, name, changes, expected in ([(1,) + c for c in BAD_CASES] +
                                            [(2,) + c for c in BAD_MPI_CASES]):
        r, hang = run_bad(name, bad_deck(**changes), nprocs=nprocs)
        problem = pkdtest.malformed_input_problem(name, r, hang, expected)
        if problem:
            problems.append(problem)
    if problems:
        raise AssertionError(f"{len(problems)} of {len(BAD_CASES) + len(BAD_MPI_CASES)} "
                             f"cases:\n" + "\n".join(problems))
    return (f"{len(BAD_CASES)} malformed wall commands/files on 1 rank and "
            f"{len(BAD_MPI_CASES)} on 2 ranks each failed with a message")


def test_valid_controls_run():
    """The controls of the malformed cases: the template deck, a valid wall file and a valid
    STL run (so the failures above are the mistakes', not the template's)."""
    notes = []
    for name, changes in (("control_plane", {}),
                          ("control_file", fix("file good.walls")),
                          ("control_stl", fix("stl good.stl scale 1.0 origin 0 0 0 en 0.5")),
                          ("control_all_types", {"fix": "\n".join([
                              PLANE,
                              "fix w2 all wall/pkd disk origin 0 0 2 orient 0 0 1 radius 1 "
                              "hole-radius 0.5",
                              "fix w3 all wall/pkd rectangle origin 1 1 1 vertex1 1 0 0 "
                              "vertex2 0 1 0",
                              "fix w4 all wall/pkd triangle origin 1 1 2 vertex1 1 0 0 "
                              "vertex2 0 1 0",
                              "fix w5 all wall/pkd cylinder-infinite origin 0 0 0 orient 0 0 1 "
                              "radius 2.5 ang-speed 1",
                              "fix w6 all wall/pkd cylinder-finite origin 0 0 0 orient 0 0 1 "
                              "radius 2.5 length 2 taper 0.2",
                              "fix w7 all wall/pkd shell origin 0 0 0 orient 0 0 1 radius 2.8 "
                              "open-angle 90 osc-ampl 0.01 osc-freq 2 osc-vec 0 0 1 "
                              "osc-phase 30 epsn 0.8 k_n 2e4 mu_s 0.3"])})):
        r, hang = run_bad(name, bad_deck(**changes))
        assert not hang, f"{name}: {hang}"
        assert r.returncode == 0, f"{name}: valid input rejected: {r.error_text()}"
        notes.append(name)
    return "ran: " + ", ".join(notes)


if __name__ == "__main__":
    pkdtest.main([test_stock_forces_and_torques, test_rank_count_invariance,
                  test_restart_round_trip, test_restart_with_another_wall_count_fails,
                  test_malformed_walls_fail_with_message,
                  test_valid_controls_run])
