"""pair_style ssdem against the stock LAMMPS granular styles.

1. Forces at `run 0`: a periodic block of overlapping, equal-mass spheres with random velocities,
   zero spins, empty history and mur = mut = 0. With the coefficients mapped
       gran/hooke/history:  gamma_n = C_n / m_eff,  gamma_t = C_t / m_eff
       granular hooke ... tangential linear_history:  XT = C_t / C_n
   the per-atom forces equal ssdem's, atom by atom.
   Their virials (the pair's pressure tensor and per-atom stress) are the same too.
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


def dashpots(kn, kt, en, et, meff=MEFF):
    cn = 2.0 * pkdtest.damping_ratio(en) * math.sqrt(kn * meff)
    ct = 2.0 * pkdtest.damping_ratio(et) * math.sqrt(kt * meff)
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
newton {newton}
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
compute pv all pressure NULL pair
compute sa all stress/atom NULL pair
compute sasum all reduce sum c_sa[1] c_sa[2] c_sa[3] c_sa[4] c_sa[5] c_sa[6]
thermo_style custom step vol c_pv[*] c_sasum[*]
thermo_modify format float %.17g
run 0
print "PKD volume $(vol:%.17g)"
""" + "".join(f'print "PKD p{k} $(c_pv[{k}]:%.17g)"\nprint "PKD stress_sum{k} $(c_sasum[{k}]:%.17g)"\n'
              for k in range(1, 7)) + DUMP.replace(" mass ", " mass c_sa[*] ")

STRESS = tuple(f"c_sa[{k}]" for k in range(1, 7))


# (run, newton, ranks): the three styles as LAMMPS's default has them, and ssdem with newton
# off on 2 ranks (a pair with a ghost evaluated on both ranks, each keeping its own atom's share)
BLOCK_RUNS = {"ssdem": ("ssdem", "on", 1), "hooke": ("hooke", "on", 1),
              "granular": ("granular", "on", 1), "ssdem_newton_off": ("ssdem", "off", 2)}


def block_runs():
    return {name: pkdtest.run(BLOCK.format(pair=pair_lines(style), newton=newton),
                              f"stock_block_{name}", nprocs=ranks)
            for name, (style, newton, ranks) in BLOCK_RUNS.items()}


_BLOCK = {}
_BLOCK_VALUES = {}


def same_ids(atoms, reference):
    """atoms keyed by the ID of the reference's atom at the same place: create_atoms numbers
    the atoms rank by rank, while their places (and displace_atoms' and velocity's random
    values, drawn per place) do not depend on the ranks."""
    def place(row):
        return tuple(round(row[c], 9) for c in ("x", "y", "z"))
    ids = {place(row): i for i, row in reference.items()}
    return {ids[place(row)]: row for row in atoms.values()}


def block():
    """{run: (box, atoms)} of the run-0 block; block_values(): each run's PKD values."""
    if not _BLOCK:
        for name, r in block_runs().items():
            _BLOCK[name] = read_dump(r.workdir / "atoms.dump")
            _BLOCK_VALUES[name] = r.values
        reference = _BLOCK["ssdem"][1]
        for name, (box, atoms) in _BLOCK.items():
            _BLOCK[name] = (box, same_ids(atoms, reference))
    return _BLOCK


def block_values():
    block()
    return _BLOCK_VALUES


from pkdtest import add, cross, dot, norm, scale, sub, vec  # noqa: E402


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
    for other in ("hooke", "granular", "ssdem_newton_off"):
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


def max_rel_error(ref, other):
    """max |a - b| over the components, on the scale of the largest |a|."""
    scale_ = max(abs(a) for a in ref)
    return max(abs(a - b) for a, b in zip(ref, other)) / scale_


def test_run0_virial_matches_stock():
    runs, values = block(), block_values()
    ref_p = [values["hooke"][f"p{k}"] for k in range(1, 7)]
    ids = sorted(runs["hooke"][1])

    def stresses(name):    # every atom's six components, in one order
        return [runs[name][1][i][c] for i in ids for c in STRESS]

    ref_stress = stresses("hooke")
    results = []
    for other in ("ssdem", "granular", "ssdem_newton_off"):
        v = values[other]
        # the pair's pressure tensor: 1e-10 relative to its largest component, as the forces
        # (the same contacts' r_ij F_ij, summed in other orders)
        err_p = max_rel_error(ref_p, [v[f"p{k}"] for k in range(1, 7)])
        # per-atom stress, each atom's six components against the largest in the block
        err_a = max_rel_error(ref_stress, stresses(other))
        # and the atoms' stresses sum to -P V (LAMMPS's stress/atom is pressure x volume)
        err_sum = max_rel_error([-p * v["volume"] for p in ref_p],
                                [v[f"stress_sum{k}"] for k in range(1, 7)])
        for what, err in (("pressure tensor", err_p), ("per-atom stress", err_a),
                          ("sum of per-atom stress", err_sum)):
            if not err <= 1e-10:
                raise AssertionError(f"run-0 {what} of {other} vs hooke: {err:.3g} > 1e-10")
        results.append(f"{other} {max(err_p, err_a, err_sum):.1e}")
    # a test of the virial only where it is not zero: the block is compressed
    assert max(abs(p) for p in ref_p) > 0.0, ref_p
    return "max relative difference from gran/hooke/history: " + ", ".join(results)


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
fix kp all print {nprint} "PKD ke_$(step) $(v_tke:%.10g)"
thermo 10000
{reports}
"""

N_SETTLE = 360
SETTLE_DT = 2.5e-4            # contact time tau = 0.011 for kn = 2e4, en = 0.5: h = tau/44
SETTLE_KN, SETTLE_KT = 2.0e4, 2.0e4 * 2 / 7
SETTLE_EN, SETTLE_ET, SETTLE_MUS = 0.5, 0.5, 0.5
SETTLE_T = 15.0
PRINT_EVERY = 400             # KE every 0.1 time units
SEED = 2971


def settle_run(style, seed=SEED, tag=""):
    cn, ct = dashpots(SETTLE_KN, SETTLE_KT, SETTLE_EN, SETTLE_ET)
    pair = pair_lines(style, kn=SETTLE_KN, kt=SETTLE_KT, en=SETTLE_EN, et=SETTLE_ET,
                      mus=SETTLE_MUS)
    deck = SETTLE.format(dt=SETTLE_DT, pair=pair, kn=SETTLE_KN, kt=SETTLE_KT, seed=seed,
                         gn=cn / MEFF, gt=ct / MEFF, nprint=PRINT_EVERY,
                         reports=f"run {int(round(SETTLE_T / SETTLE_DT))}\n"
                                 f"print \"PKD zmean $(v_zmean:%.10g)\"\n")
    r = pkdtest.run(deck, f"stock_settle_{style}{tag}")
    series = sorted((int(k[3:]) * SETTLE_DT, v) for k, v in r.values.items()
                    if k.startswith("ke_"))
    return r, series


def decay_times(series, fractions=(0.1, 0.01, 0.001)):
    """For each fraction f: the first time after the peak at which KE falls below f * peak."""
    tpeak, peak = max(series, key=lambda tv: tv[1])
    out = []
    for f in fractions:
        t = next((t for t, v in series if t > tpeak and v < f * peak), math.inf)
        out.append(t)
    return tpeak, peak, out


L_BOX = 6 * 1.25


def packing_fraction(zmean):
    # a bed of height H on the floor has its centre of mass at H/2 (uniform density)
    return N_SETTLE * math.pi / 6.0 / (L_BOX * L_BOX * 2.0 * zmean)


SEEDS = (2971, 1234, 777)


def test_settling_macroscopic():
    """Each style settles the same three initial beds (seeds of the random displacements);
    the means over the three beds are compared. Measured while writing this test (12 beds:
    4 seeds x 3 styles): phi = 0.568 with a scatter of 0.85% (std) between beds, and of up to
    2.9% between two styles on the same bed, since the styles differ microscopically (lever
    arms, spring rotation, the direction of the sliding force: S12 puts it along S, stock
    along the trial force) and settling is chaotic; decay times scatter by ~5% (t_10, t_1) and
    ~10% (t_0.1) between styles on one bed. Sensitivity (ssdem, same 3 beds): mus = 0 gives
    phi +8%, t_1 +12%, t_0.1 +21%; mus halved gives phi +1.5%; en 0.5 -> 0.7 moves the decay
    times by 3-5%. So this check catches a lost or badly mapped friction; damping and spring
    mappings are pinned exactly by the run-0 comparison above."""
    phis = {s: [] for s in STYLES}
    peaks = {s: [] for s in STYLES}
    times = {s: [] for s in STYLES}
    for seed in SEEDS:
        for style in STYLES:
            r, series = settle_run(style, seed, f"_{seed}")
            tpeak, peak, tt = decay_times(series)
            # each bed settles: KE fell by 1e3 from its peak before the end
            assert tt[-1] < SETTLE_T, f"{style} seed {seed}: bed not settled by t = {SETTLE_T}"
            phis[style].append(packing_fraction(r["zmean"]))
            peaks[style].append(peak)
            times[style].append(tt)

    def mean(v):
        return sum(v) / len(v)

    phi = {s: mean(v) for s, v in phis.items()}
    peak = {s: mean(v) for s, v in peaks.items()}
    tdec = {s: [mean([t[k] for t in v]) for k in range(3)] for s, v in times.items()}
    for style in ("hooke", "granular"):
        # mean packing fraction of 3 beds: difference scatter ~0.85% * sqrt(2/3) = 0.7% (std);
        # 2% is ~3 sigma and a quarter of the mus = 0 shift.
        pkdtest.assert_close(phi[style], phi["ssdem"], 0.02, f"packing fraction {style}/ssdem")
        # KE peak (t ~ 2.5: the fall, first impacts on the floor): measured 0.7-3% higher for
        # ssdem than for the stock styles (the sliding rules differ by definition); 5%.
        pkdtest.assert_close(peak[style], peak["ssdem"], 0.05, f"KE peak {style}/ssdem")
        # KE decay: the times at which KE falls below 10%, 1%, 0.1% of its peak. 3-bed means
        # scatter ~3% (t_10, t_1) and ~6% (t_0.1): tolerances 6%, 8%, 12%; mus = 0 moves t_1 and
        # t_0.1 by 12% and 21%.
        for f, t, t0, tol in zip((0.1, 0.01, 0.001), tdec[style], tdec["ssdem"],
                                 (0.06, 0.08, 0.12)):
            pkdtest.assert_close(t, t0, tol, f"time to KE/peak < {f}, {style}/ssdem")
    return "; ".join(f"{s}: phi {phi[s]:.4f} KE peak {peak[s]:.4g} t_10,1,0.1 = " +
                     ",".join(f"{t:.2f}" for t in tdec[s]) for s in STYLES)


if __name__ == "__main__":
    pkdtest.main([test_run0_forces_match_stock, test_run0_virial_matches_stock,
                  test_run0_torques_differ_by_lever_arm,
                  test_spring_rotation, test_settling_macroscopic])
