"""pair_style ssdem against the stock LAMMPS granular styles.

1. Forces at `run 0`: a periodic block of overlapping, equal-mass spheres with random velocities,
   zero spins, empty history and mur = mut = 0. With the coefficients mapped
       gran/hooke/history:  gamma_n = C_n / m_eff,  gamma_t = C_t / m_eff
       granular hooke ... tangential linear_history:  XT = C_t / C_n
   the per-atom forces equal ssdem's, atom by atom.
2. Torques at `run 0`: ssdem's tangential-force torque uses the S12 lever arm
   l_p = (s_p^2 - s_n^2 + r^2) / (2 r) where gran/hooke/history uses the radius. Each contact's
   torque is the same vector times l_p / radius: checked per atom against a reference sum.
3. Spring rotation: a stuck pair rolling rigidly (one sphere orbiting a fixed one without slip).
   ssdem turns its spring with the normal and keeps |S|; gran/hooke/history projects it onto
   the new tangent plane each step, so |S| shrinks by exactly cos(theta) per step.
4. A few hundred spheres poured onto a floor under gravity: bed packing fraction and kinetic
   energy decay agree between the three styles within the scatter of the chaotic settling.
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

# ---------------------------------------------------------------------------------------------
# coefficient mapping (equal masses: gamma = C / m_eff is a constant)

KN, KT, EN, ET = 1.0e4, 3.0e3, 0.7, 0.5
MUS_HIGH = 1.0e3   # Coulomb limit never reached at run 0: see the caveat in check 1
DENSITY, DIAMETER = 1.0, 1.0
MASS = DENSITY * math.pi / 6.0 * DIAMETER ** 3
MEFF = MASS / 2.0


def zeta(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def dashpots(kn, kt, en, et, meff=MEFF):
    cn = 2.0 * zeta(en) * math.sqrt(kn * meff)
    ct = 2.0 * zeta(et) * math.sqrt(kt * meff)
    return cn, ct


def pair_lines(style, kn=KN, kt=KT, en=EN, et=ET, mus=MUS_HIGH):
    """pair_style and pair_coeff for the same physics in each style."""
    cn, ct = dashpots(kn, kt, en, et)
    if style == "ssdem":
        return (f"pair_style ssdem overlap/warn 0.5 overlap/error 0.9\n"
                f"pair_coeff * * kn {kn!r} kt {kt!r} en {en!r} et {et!r} mus {mus!r}\n")
    if style == "hooke":
        gn, gt = cn / MEFF, ct / MEFF
        return (f"pair_style gran/hooke/history {kn!r} {kt!r} {gn!r} {gt!r} {mus!r} 1\n"
                f"pair_coeff * *\n")
    if style == "granular":
        xt = ct / cn if cn > 0 else 0.0
        return (f"pair_style granular\n"
                f"pair_coeff * * hooke {kn!r} {en!r} damping coeff_restitution "
                f"tangential linear_history {kt!r} {xt!r} {mus!r}\n")
    raise ValueError(style)


STYLES = ("ssdem", "hooke", "granular")


def read_dump(path):
    """write_dump custom file -> (box lengths, {id: dict of columns})."""
    lines = Path(path).read_text().splitlines()
    i = lines.index("ITEM: BOX BOUNDS pp pp pp") if "ITEM: BOX BOUNDS pp pp pp" in lines else None
    box = None
    if i is not None:
        box = [float(l.split()[1]) - float(l.split()[0]) for l in lines[i + 1:i + 4]]
    head = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    cols = lines[head].split()[2:]
    atoms = {}
    for l in lines[head + 1:]:
        vals = l.split()
        row = dict(zip(cols, (float(v) for v in vals)))
        atoms[int(row["id"])] = row
    return box, atoms


DUMP = ("write_dump all custom atoms.dump id x y z vx vy vz fx fy fz tqx tqy tqz radius mass "
        "modify format float %.17g\n")

# ---------------------------------------------------------------------------------------------
# 1 + 2: run 0 on an overlapping block

BLOCK = """\
units lj
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary p p p
lattice sc $(1.0/0.96^3)
region box block 0 4 0 4 0 3
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.03 0.03 0.03 4928 units box
set type 1 diameter 1.0
set type 1 density 1.0
velocity all create 2.0 87287 loop geom
timestep 1e-4
{pair}
fix 1 all nve/sphere
run 0
""" + DUMP


def block_runs():
    return {s: pkdtest.run(BLOCK.format(pair=pair_lines(s)), f"stock_block_{s}") for s in STYLES}


_BLOCK = {}


def block():
    if not _BLOCK:
        for s, r in block_runs().items():
            _BLOCK[s] = read_dump(r.workdir / "atoms.dump")
    return _BLOCK


def vec(row, a, b, c):
    return (row[a], row[b], row[c])


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(s, a):
    return tuple(s * x for x in a)


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def max_rel_vec_error(ref, other, key):
    """max over atoms of |a - b| / (largest |a| in the system): an atom whose force nearly
    cancels is compared on the scale of the forces around it, not on its own tiny value."""
    scale_ = max(norm(vec(row, *key)) for row in ref.values())
    worst = 0.0
    for i, row in ref.items():
        worst = max(worst, norm(sub(vec(row, *key), vec(other[i], *key))) / scale_)
    return worst, scale_


def test_run0_forces_match_stock():
    runs = block()
    box, ss = runs["ssdem"]
    # the configuration really is a dense overlapping block: every atom has contacts
    assert len(ss) == 48, len(ss)
    results = []
    for other in ("hooke", "granular"):
        err, fscale = max_rel_vec_error(ss, runs[other][1], ("fx", "fy", "fz"))
        # 1e-10 relative (the requirement): the three styles evaluate the same algebraic
        # expression (spring + dashpot, at run 0 an empty spring so the tangential force is
        # pure damping, -C_t u_t) in different orders of operations; round-off on sums of about
        # six contacts of comparable size is ~1e-15 relative. 1e-10 leaves five decades of room
        # while any mapping error (a missing factor, m vs m_eff, the wrong zeta) is >= 1e-3.
        if not err <= 1e-10:
            raise AssertionError(f"run-0 forces of ssdem vs {other}: max |dF|/max|F| = {err:.3g}"
                                 f" > 1e-10 (force scale {fscale:.4g})")
        results.append(f"{other} {err:.1e}")
    return "max |dF|/|F|max: " + ", ".join(results)


def contacts(atoms, box):
    """every overlapping pair (i<j) with minimum-image separation del = x_i - x_j."""
    ids = sorted(atoms)
    out = []
    for a in range(len(ids)):
        for b in range(a + 1, len(ids)):
            i, j = ids[a], ids[b]
            d = list(sub(vec(atoms[i], "x", "y", "z"), vec(atoms[j], "x", "y", "z")))
            for k in range(3):
                d[k] -= box[k] * round(d[k] / box[k])
            r = norm(d)
            if r < atoms[i]["radius"] + atoms[j]["radius"]:
                out.append((i, j, tuple(d), r))
    return out


def reference_torques(atoms, box, lever):
    """Per-atom torques of the tangential forces at run 0 (empty spring, zero spins: the
    tangential force on i is -gamma_t m_eff v_t with v_t the tangential relative velocity),
    each contact's torque on i being (-arm_i n) x f_t with n from j to i. lever(i, j, r)
    gives the arm. This is the stock gran/hooke/history expression, written out."""
    _, ct = dashpots(KN, KT, EN, ET)
    tq = {i: (0.0, 0.0, 0.0) for i in atoms}
    for i, j, d, r in contacts(atoms, box):
        n = scale(1.0 / r, d)
        vr = sub(vec(atoms[i], "vx", "vy", "vz"), vec(atoms[j], "vx", "vy", "vz"))
        vt = sub(vr, scale(dot(vr, n), n))
        ft_i = scale(-ct, vt)
        tq[i] = add(tq[i], scale(-lever(i, j, r), cross(n, ft_i)))
        # on j: force -ft_i, normal -n: (-arm_j (-n)) x (-ft_i) = -arm_j n x ft_i
        tq[j] = add(tq[j], scale(-lever(j, i, r), cross(n, ft_i)))
    return tq


def torque_error(atoms, ref):
    scale_ = max(norm(t) for t in ref.values())
    return max(norm(sub(vec(atoms[i], "tqx", "tqy", "tqz"), ref[i])) for i in atoms) / scale_


def test_run0_torques_differ_by_lever_arm():
    runs = block()
    box, ss = runs["ssdem"]
    _, hk = runs["hooke"]
    rad = {i: row["radius"] for i, row in ss.items()}

    def radius_arm(i, j, r):
        return rad[i]

    def s12_arm(i, j, r):
        return (rad[i] ** 2 - rad[j] ** 2 + r * r) / (2.0 * r)

    nc = len(contacts(ss, box))
    assert nc >= 100, f"only {nc} contacts: the block is not dense enough to test torques"
    ref_stock = reference_torques(ss, box, radius_arm)
    ref_s12 = reference_torques(ss, box, s12_arm)
    # The reference reproduces gran/hooke/history's torques (validates the reference itself):
    # same expression, round-off only; 1e-10 as for the forces.
    e_stock = torque_error(hk, ref_stock)
    assert e_stock <= 1e-10, f"reference vs gran/hooke/history torques: {e_stock:.3g}"
    # ssdem's torques are the same contacts with the arm l_p instead of the radius: 1e-10.
    e_s12 = torque_error(ss, ref_s12)
    assert e_s12 <= 1e-10, f"ssdem torques vs l_p-arm reference: {e_s12:.3g}"
    # ... and the difference has the expected size, atom by atom: ssdem - stock equals the
    # reference's (l_p - R)/R part, whose size is the overlap / (2R) of each contact (a few %
    # here). Tolerance 1e-9 of that difference's own scale: round-off ~1e-16 of the torque
    # scale divided by a difference that is ~5% of it.
    pred = {i: sub(ref_s12[i], ref_stock[i]) for i in ss}
    pred_scale = max(norm(p) for p in pred.values())
    tq_scale = max(norm(t) for t in ref_stock.values())
    actual_err = max(norm(sub(sub(vec(ss[i], "tqx", "tqy", "tqz"), vec(hk[i], "tqx", "tqy", "tqz")),
                              pred[i])) for i in ss) / pred_scale
    assert actual_err <= 1e-9, f"ssdem - stock torque vs predicted l_p/R difference: {actual_err:.3g}"
    mean_overlap = sum(2 * rad[i] - r for i, j, d, r in contacts(ss, box)) / nc
    # the difference is resolved far above round-off (it is ~overlap/2R ~ 1e-2 of the torque)
    diff = pred_scale / tq_scale
    assert diff > 1e-3, f"lever-arm difference {diff:.3g} too small to be a test"
    # granular's torque arm is dist_to_contact = R - overlap/2, which equals l_p for equal
    # radii: its torques match ssdem's reference exactly (1e-10, round-off only).
    _, gr = runs["granular"]
    e_gr = torque_error(gr, ref_s12)
    assert e_gr <= 1e-10, f"granular torques vs l_p-arm reference: {e_gr:.3g}"
    return (f"{nc} contacts; hooke vs ref {e_stock:.1e}; ssdem vs l_p ref {e_s12:.1e}; "
            f"ssdem-stock = predicted to {actual_err:.1e}, size {diff:.3g} of torque "
            f"(mean overlap/2R {mean_overlap / 2:.3g});"
            f" granular vs l_p ref {e_gr:.1e}")


# ---------------------------------------------------------------------------------------------
# 3: spring rotation, a stuck pair rolling without slip

R0, SEP = 0.5, 0.99          # radii, centre distance (overlap 0.01 = 2% of R)
OMEGA_ORBIT = 5.0            # orbit rate of atom 2 about atom 1
DT_ROT = 1.0e-4
N_LOAD, N_ORBIT = 200, 3142  # orbit: theta = OMEGA dt = 5e-4 per step, a quarter turn in all
SPIN_LOAD = 2.0              # atom 2 spins in place first: loads the spring

ROT = """\
units lj
atom_style sphere
atom_modify map array
comm_modify vel yes
boundary f f f
region box block -3 3 -3 3 -3 3
create_box 1 box
create_atoms 1 single 0 0 0
create_atoms 1 single {sep!r} 0 0
set type 1 diameter 1.0
set type 1 density 1.0
group two id 2
timestep {dt!r}
{pair}
neighbor 0.5 bin
# stage 1: atom 2 spins about z in place; the spring grows along y (tangent, in the orbit plane)
set atom 2 omega 0 0 {spin!r}
run {nload}
""" + DUMP.replace("atoms.dump", "loaded.dump") + """\
# stage 2: atom 2 orbits atom 1 about z at distance {sep!r}, rolling without slip in this style's
# kinematics (spin {spin2!r}); positions and velocities prescribed exactly, no integration.
set atom 2 omega 0 0 {spin2!r}
variable ph equal {om!r}*(step-{nload})*dt
variable px equal {sep!r}*(cos(v_ph)-1)
variable py equal {sep!r}*sin(v_ph)
variable vx equal -{sep!r}*{om!r}*sin(v_ph)
variable vy equal {sep!r}*{om!r}*cos(v_ph)
fix m two move variable v_px v_py NULL v_vx v_vy NULL
run {norbit}
""" + DUMP.replace("atoms.dump", "orbited.dump")


def tangential_force(dumpfile):
    box, atoms = read_dump(dumpfile)
    a, b = atoms[1], atoms[2]
    n = sub(vec(b, "x", "y", "z"), vec(a, "x", "y", "z"))
    n = scale(1.0 / norm(n), n)
    f = vec(a, "fx", "fy", "fz")
    ft = sub(f, scale(dot(f, n), n))
    return norm(ft), norm(sub(vec(b, "x", "y", "z"), vec(a, "x", "y", "z")))


def test_spring_rotation():
    # elastic, frictional: en = et = 1 leaves no dashpot, so |F_t| = kt |S| exactly; mus 10 is
    # far above kt|S| / (kn overlap) ~ 0.06: the contact stays stuck throughout.
    ln = SEP / 2.0   # S12 lever arm for equal radii
    spin2 = {"ssdem": OMEGA_ORBIT * SEP / ln,     # u = v2 + l_n (n x w2) = 0
             "hooke": OMEGA_ORBIT * SEP / R0}     # stock: v2 + R (n x w2) = 0
    res = {}
    for style in ("ssdem", "hooke"):
        deck = ROT.format(sep=SEP, dt=DT_ROT, pair=pair_lines(style, en=1.0, et=1.0, mus=10.0),
                          spin=SPIN_LOAD, nload=N_LOAD, spin2=spin2[style], om=OMEGA_ORBIT,
                          norbit=N_ORBIT)
        r = pkdtest.run(deck, f"stock_rotation_{style}")
        f0, r0 = tangential_force(r.workdir / "loaded.dump")
        f1, r1 = tangential_force(r.workdir / "orbited.dump")
        # the orbit keeps the distance (prescribed), so the normal force is unchanged
        assert abs(r1 - SEP) < 1e-12 and abs(r0 - SEP) < 1e-12, (r0, r1)
        res[style] = (f0, f1)

    # stage 1: |S| = arm * spin * t with arm = l_n (ssdem) or R (stock): the ratio of the loaded
    # tangential forces is l_n / R = SEP / (2 R0) = 0.99 exactly (linear growth, no rotation of
    # the normal); 1e-10 relative: round-off of N_LOAD additions is ~1e-14.
    pkdtest.assert_close(res["ssdem"][0] / res["hooke"][0], ln / R0, 1e-10,
                         "loaded spring ssdem/stock (l_n/R)")
    pkdtest.assert_close(res["ssdem"][0], KT * ln * SPIN_LOAD * N_LOAD * DT_ROT, 1e-10,
                         "ssdem loaded spring kt * l_n * w * t")
    # stage 2, ssdem: the spring turns rigidly with the normal (Rodrigues rotation, exactly
    # orthogonal), |S| kept; u = 0 up to round-off (velocities are analytic). Each step's
    # rotation changes |S| by ~1 ulp (2.2e-16), which may accumulate systematically over the
    # N = 3142 steps: N * 2.2e-16 * (a few operations) ~ 3e-12; 1e-11 allows that and is still
    # 4e7 times smaller than the stock loss measured below.
    ss_ratio = res["ssdem"][1] / res["ssdem"][0]
    pkdtest.assert_close(ss_ratio, 1.0, 1e-11, "ssdem |S| after a quarter turn")
    # stage 2, gran/hooke/history: each step the spring is projected onto the new tangent plane;
    # S lies in the orbit plane, so |S| shrinks by cos(theta), theta = OMEGA dt:
    # cos(theta)^N = exp(-N theta^2 / 2) = 0.99961 for a quarter turn. The stock relative
    # velocity is zero by the choice of spin, so the prediction is exact; 1e-9 relative covers
    # round-off of N multiplications (~1e-13) and still resolves the 3.9e-4 loss 1e5 times.
    theta = OMEGA_ORBIT * DT_ROT
    expected = math.cos(theta) ** N_ORBIT
    hk_ratio = res["hooke"][1] / res["hooke"][0]
    pkdtest.assert_close(hk_ratio, expected, 1e-9, "gran/hooke/history |S| after a quarter turn")
    assert abs(ss_ratio - hk_ratio) > 1e-4, "the rotation difference was not resolved"
    return (f"|S| kept by ssdem to {abs(ss_ratio - 1):.1e}; stock loses {1 - hk_ratio:.3e} "
            f"(cos^N theta predicts {1 - expected:.3e})")


# ---------------------------------------------------------------------------------------------
# 4: settling under gravity

SETTLE = """\
units lj
atom_style sphere
comm_modify vel yes
boundary p p f
lattice sc $(1.0/1.25^3)
region box block 0 6 0 6 0 24
region fill block 0 6 0.0 6 0.8 10.8
create_box 1 box
create_atoms 1 region fill
displace_atoms all random 0.1 0.1 0.1 {seed} units box
set type 1 diameter 1.0
set type 1 density 1.0
velocity all create 0.5 5813 loop geom
timestep {dt!r}
{pair}
fix 1 all nve/sphere
fix g all gravity 1.0 vector 0 0 -1
# the floor: the same wall model for every pair style
fix floor all wall/gran hooke/history {kn!r} {kt!r} {gn!r} {gt!r} 0.5 1 zplane 0.0 NULL
compute ke all ke
compute rke all erotate/sphere
variable zmean equal xcm(all,z)
variable tke equal c_ke+c_rke
thermo_style custom step c_ke c_rke v_zmean
fix kp all print {nprint} "PKD ke_$(step) $(v_tke:%.10g)" screen no
thermo 2500
{reports}
"""

N_SETTLE = 360
SETTLE_DT = 2.5e-4            # contact time tau = 0.011 for kn = 2e4, en = 0.5: h = tau/44
SETTLE_KN, SETTLE_KT = 2.0e4, 2.0e4 * 2 / 7
SETTLE_EN, SETTLE_ET, SETTLE_MUS = 0.5, 0.5, 0.5
T_REPORT = (2.5, 5.0, 7.5, 10.0, 15.0)


def settle_runs():
    steps_done = 0
    reports = []
    for k, t in enumerate(T_REPORT):
        n = int(round(t / SETTLE_DT)) - steps_done
        steps_done += n
        reports.append(f"run {n}\nprint \"PKD ke{k} $(v_tke:%.10g)\"\n"
                       f"print \"PKD zmean{k} $(v_zmean:%.10g)\"")
    cn, ct = dashpots(SETTLE_KN, SETTLE_KT, SETTLE_EN, SETTLE_ET)
    out = {}
    for style in STYLES:
        pair = pair_lines(style, kn=SETTLE_KN, kt=SETTLE_KT, en=SETTLE_EN, et=SETTLE_ET,
                          mus=SETTLE_MUS)
        deck = SETTLE.format(dt=SETTLE_DT, pair=pair, kn=SETTLE_KN, kt=SETTLE_KT,
                             gn=cn / MEFF, gt=ct / MEFF, reports="\n".join(reports))
        out[style] = pkdtest.run(deck, f"stock_settle_{style}")
    return out


def test_settling_macroscopic():
    runs = settle_runs()
    last = len(T_REPORT) - 1
    L = 6 * 1.25
    vol = N_SETTLE * math.pi / 6.0

    def phi(r):
        # a bed of height H on the floor has its centre of mass at H/2 (uniform density)
        return vol / (L * L * 2.0 * r[f"zmean{last}"])

    notes = []
    ss = runs["ssdem"]
    for style in ("hooke", "granular"):
        o = runs[style]
        # Packing fraction of the settled bed (phi ~ 0.6): the three models share the normal
        # law exactly and differ in O(overlap/R) ~ 1e-3 lever arms, the spring rotation and the
        # slip rule of an empty spring; the final packing of 360 chaotically colliding spheres
        # varies by about 1% between microscopically different histories (measured: ssdem with
        # other random seeds gave phi within 0.7%, stock styles within 1%). 3% relative allows
        # that scatter and still fails for a wrong friction or damping mapping (mus = 0 gives a
        # 5-8% denser bed, en wrong by 0.2 changes the settling time by far more).
        pkdtest.assert_close(phi(o), phi(ss), 0.03, f"packing fraction {style} vs ssdem")
        # Kinetic energy: during the fall (t = 2.5) it is set by gravity and the first
        # impacts; 10% relative. Later it decays by orders of magnitude with large relative
        # fluctuations: compare its logarithm within a factor of 3 and check both have decayed
        # by at least 1e3 from the fall peak by t = 15 (a settled bed).
        pkdtest.assert_close(o["ke0"], ss["ke0"], 0.10, f"KE at t=2.5, {style} vs ssdem")
        for k in range(1, len(T_REPORT) - 1):
            ratio = o[f"ke{k}"] / ss[f"ke{k}"]
            assert 1 / 3 <= ratio <= 3, f"KE at t={T_REPORT[k]}: {style}/ssdem = {ratio:.3g}"
        notes.append(f"{style}: phi {phi(o):.4f} KE " +
                     " ".join(f"{o[f'ke{k}']:.3g}" for k in range(len(T_REPORT))))
    for style, r in runs.items():
        peak = max(r[f"ke{k}"] for k in range(len(T_REPORT)))
        assert r[f"ke{last}"] < 1e-3 * peak, f"{style}: bed not settled: KE {r[f'ke{last}']}"
    notes.insert(0, f"ssdem: phi {phi(ss):.4f} KE " +
                 " ".join(f"{ss[f'ke{k}']:.3g}" for k in range(len(T_REPORT))))
    return "; ".join(notes)


if __name__ == "__main__":
    pkdtest.main([test_run0_forces_match_stock, test_run0_torques_differ_by_lever_arm,
                  test_spring_rotation, test_settling_macroscopic])
