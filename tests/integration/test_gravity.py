"""fix gravity/tree in real decks: forces and energy against an independent direct sum,
1 vs 2 ranks, a two-body orbit, Ewald lattices, restart, and malformed commands.

The reference sums are numpy, written here from Newton's law, independent of the plugin's code.
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

# 300 atoms of unequal masses in a unit box, open boundaries, G = 1 (lj units)
CLUSTER = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
region box block -1 2 -1 2 -1 2
create_box 1 box
region inner block 0 1 0 1 0 1
create_atoms 1 random 300 8123 inner
set type 1 diameter 0.01
variable m atom 0.5+0.6*x+0.4*y*z    # unequal masses, the same on any number of ranks
set group all mass v_m
"""


def direct_sum(x, m, G=1.0, eps=0.0, kind="none"):
    """Accelerations and potentials by brute force (Plummer softening when asked)."""
    d = x[None, :, :] - x[:, None, :]                 # d[i, j] = x_j - x_i
    r2 = (d**2).sum(-1)
    if kind == "plummer":
        r2 = r2 + eps * eps
    np.fill_diagonal(r2, np.inf)
    inv_r = 1.0 / np.sqrt(r2)
    acc = G * (m[None, :, None] * d * inv_r[:, :, None] ** 3).sum(1)
    pot = -G * (m[None, :] * inv_r).sum(1)
    return acc, pot


def atoms_array(path, cols):
    """Rows of `cols` ordered by position (x, then y, then z): create_atoms random places the
    same atoms on any number of ranks but numbers them in each rank's order."""
    atoms = pkdtest.read_atoms(path)
    ids = sorted(atoms, key=lambda i: (atoms[i]["x"], atoms[i]["y"], atoms[i]["z"]))
    return ids, np.array([[atoms[i][c] for c in cols] for i in ids])


def forces_at_run0(name, fix, nprocs=1, extra=""):
    deck = CLUSTER + f"""\
{extra}
fix g all {fix}
fix_modify g energy yes
thermo_style custom step pe f_g f_g[1] f_g[2]
thermo_modify format float %.17g
run 0
print "PKD pe $(pe:%.17g)"
print "PKD energy $(f_g:%.17g)"
print "PKD pp $(f_g[1]:%.17g)"
print "PKD pc $(f_g[2]:%.17g)"
print "PKD far $(f_g[6]:%.17g)"
write_dump all custom forces.dump id x y z mass fx fy fz f_g modify format float %.17g
"""
    r = pkdtest.run(deck, name, nprocs=nprocs)
    ids, a = atoms_array(r.workdir / "forces.dump", ["x", "y", "z", "mass", "fx", "fy", "fz", "f_g"])
    return r, a


def test_theta0_equals_direct_sum():
    r, a = forces_at_run0("gravity/theta0", "gravity/tree theta 0")
    x, m, f = a[:, :3], a[:, 3], a[:, 4:7]
    acc, pot = direct_sum(x, m)
    # round-off of a sum of 300 terms of mixed sign: a few hundred ulps of the largest term
    err = np.abs(f - m[:, None] * acc).max() / np.abs(m[:, None] * acc).max()
    assert err < 1e-12, f"max force error {err:.3g}"
    energy = 0.5 * (m * pot).sum()
    pkdtest.assert_close(r["pe"] * 300, energy, 1e-12, "thermo pe (normalized by N in lj)")
    pkdtest.assert_close(r["energy"], energy, 1e-12, "f_g energy")
    per_atom = a[:, 7]
    pkdtest.assert_close(per_atom.sum(), energy, 1e-12, "sum of per-atom energies")
    # theta 0 opens every cell: all interactions particle-particle (the count includes the
    # skipped self term of each bucket loop)
    assert 299 <= r["pp"] <= 300 and r["pc"] == 0 == r["far"], \
        f"theta 0: pp {r['pp']}, pc {r['pc']}, far {r['far']} per atom"
    return f"max relative force error {err:.2g}"


def test_plummer_softening_theta0():
    eps = 0.05
    r, a = forces_at_run0("gravity/plummer", f"gravity/tree theta 0 softening plummer eps {eps}")
    x, m, f = a[:, :3], a[:, 3], a[:, 4:7]
    acc, pot = direct_sum(x, m, eps=eps, kind="plummer")
    err = np.abs(f - m[:, None] * acc).max() / np.abs(m[:, None] * acc).max()
    assert err < 1e-12, f"max force error {err:.3g}"
    pkdtest.assert_close(r["energy"], 0.5 * (m * pot).sum(), 1e-12, "softened energy")
    return f"max relative force error {err:.2g}"


def test_tree_error_and_ranks():
    """theta 0.5, order 4: the tree's rms relative force error on this clumpy-free uniform
    cluster is ~1e-5 (unit tests measure it on a Plummer sphere); 1 vs 2 ranks differ by less
    than the tree's own error (each rank opens cells against a different target box), and at
    theta 0 by round-off only."""
    _, one = forces_at_run0("gravity/tree1", "gravity/tree theta 0.5 order 4")
    _, two = forces_at_run0("gravity/tree2", "gravity/tree theta 0.5 order 4", nprocs=2)
    x, m, f1, f2 = one[:, :3], one[:, 3], one[:, 4:7], two[:, 4:7]
    acc, _ = direct_sum(x, m)
    exact = m[:, None] * acc
    rel = lambda f: np.sqrt((((f - exact) ** 2).sum(1) / (exact**2).sum(1)).mean())
    e1, e2 = rel(f1), rel(f2)
    assert e1 < 1e-3 and e2 < 1e-3, f"rms errors {e1:.3g}, {e2:.3g}"
    _, z1 = forces_at_run0("gravity/exact1", "gravity/tree theta 0")
    _, z2 = forces_at_run0("gravity/exact2", "gravity/tree theta 0", nprocs=2)
    d = np.abs(z1[:, 4:7] - z2[:, 4:7]).max() / np.abs(z1[:, 4:7]).max()
    assert d < 1e-12, f"theta 0: 1 vs 2 ranks differ by {d:.3g}"
    # recursive bisection: comm_style tiled with fix balance rcb, sub-domains that are not a grid
    tiled = "comm_style tiled\nfix bal all balance 0 1.0 rcb\n"
    _, t2 = forces_at_run0("gravity/tiled2", "gravity/tree theta 0.5 order 4", nprocs=2,
                           extra=tiled + "balance 1.0 rcb")
    et = rel(t2[:, 4:7])
    assert et < 1e-3, f"comm_style tiled + rcb: rms error {et:.3g}"
    return (f"rms error 1 rank {e1:.2g}, 2 ranks {e2:.2g}, 2 ranks tiled/rcb {et:.2g}; "
            f"theta 0 ranks differ by {d:.2g}")


ORBIT = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
region box block -5 5 -5 5 -5 5
create_box 1 box
create_atoms 1 single -0.5 0 0
create_atoms 1 single 0.5 0 0
set group all diameter 0.01
set group all mass 1.0
# eccentricity 0.5: start at apocentre (separation 1) with the speed for a = 2/3
variable vrel equal sqrt(2.0*(2.0/1.0-1.0/(2.0/3.0)))
velocity all set 0 0 0
group a id 1
group b id 2
velocity a set 0 $(-0.5*v_vrel) 0
velocity b set 0 $(0.5*v_vrel) 0
fix g all gravity/tree theta 0
fix_modify g energy yes
fix move all nve
variable P equal 2*PI*sqrt((2.0/3.0)^3/2.0)
timestep $(v_P/{steps_per_period})
thermo_style custom step pe ke etotal
thermo_modify format float %.17g norm no
run 0
variable e0 equal $(etotal:%.17g)
run {steps}
print "PKD e0 ${{e0}}"
print "PKD efinal $(etotal:%.17g)"
print "PKD x1 $(x[1]:%.17g)"
print "PKD y1 $(y[1]:%.17g)"
"""


def orbit_after(steps_per_period, periods):
    """The two-body orbit after whole periods: the separation vector x2 - x1 (= -2 x1, the centre
    of mass stays at the origin) and the relative energy change."""
    r = pkdtest.run(ORBIT.format(steps_per_period=steps_per_period,
                                 steps=steps_per_period * periods),
                    f"gravity/orbit{steps_per_period}")
    separation = (-2 * r["x1"], -2 * r["y1"])
    return separation, abs((r["efinal"] - r["e0"]) / r["e0"])


def test_two_body_orbit_energy():
    """An orbit of eccentricity 0.5 (apocentre 1, pericentre 1/3) over 100 periods. Leapfrog is
    symplectic: the energy error oscillates within an orbit with an amplitude O((h/t_peri)^2)
    and repeats from orbit to orbit: at apocentre after 100
    whole periods it is back to < 1e-8 (measured 9e-11; a non-symplectic or wrongly kicked
    integrator drifts by 1e-3 or more). The orbit closes: the separation returns to apocentre,
    distance 1 within 1e-4 (measured 7e-6 and 5e-7: a small phase lag on the flat
    top of r(t)), at an angle that is the leapfrog's precession, second order in h:
    400 and 800 steps per period give angles in the ratio 4 (measured 4.00). A wrong force (G,
    mass, the 1/r^2 law) gives another period and another orbit, which fails both."""
    periods = 100
    (sx, sy), drift = orbit_after(400, periods)
    (fx, fy), fine_drift = orbit_after(800, periods)
    for name, d in (("400", drift), ("800", fine_drift)):
        assert d < 1e-8, f"{name} steps per period: energy changed by {d:.3g} of |E| over 100 orbits"
    for name, (x, y) in (("400", (sx, sy)), ("800", (fx, fy))):
        radius = math.hypot(x, y)
        assert abs(radius - 1.0) < 1e-4, \
            f"{name} steps per period: separation {radius!r} after 100 periods, not apocentre 1"
    precession, fine_precession = math.atan2(sy, sx), math.atan2(fy, fx)
    ratio = precession / fine_precession
    assert abs(precession) < 0.2 and 3.8 < ratio < 4.2, \
        (f"precession after 100 periods {precession:.4g} rad at 400 steps per period, "
         f"{fine_precession:.4g} at 800: ratio {ratio:.3g}, not 4 (second order)")
    return (f"energy back to {drift:.1g} at apocentre after 100 periods; precession "
            f"{precession:.3g} rad (400 steps per period) / {fine_precession:.3g} (800) = {ratio:.3f}")


LATTICE = """\
units lj
atom_style sphere
atom_modify map array
boundary p p p
lattice {kind} 1.0
region box block 0 {n} 0 {n} 0 {n}
create_box 1 box
create_atoms 1 box
set group all diameter 0.01
set group all mass 1.0
fix g all gravity/tree theta {theta} periodic ewald replicas {replicas}
compute f all property/atom fx fy fz
compute fxmax all reduce max c_f[1]
compute fxmin all reduce min c_f[1]
compute fzmax all reduce max c_f[3]
thermo_style custom step pe c_fxmax c_fxmin c_fzmax
run 0
print "PKD energy $(f_g:%.17g)"
print "PKD fxmax $(c_fxmax:%.17g)"
print "PKD fxmin $(c_fxmin:%.17g)"
print "PKD fzmax $(c_fzmax:%.17g)"
print "PKD natoms $(atoms)"
"""

# Energy per particle of a simple cubic lattice of unit masses, spacing a, in a neutralising
# background: (-G m^2 / 2) zeta / a with zeta = -2.8372975 the sc lattice sum (the Madelung
# constant of the sc Wigner crystal, whose Coulomb energy is -1.4186487 q^2/a). Gravity attracts,
# so the sign is the opposite of Coulomb's: E/N = +1.4186487 G m^2 / a (a lattice is as far from
# clumped as matter can be: above the uniform background's zero).
SC_CONSTANT = 1.4186487


def test_ewald_lattice():
    """By symmetry every atom of a Bravais lattice feels zero force. The tree walks the images
    within `replicas` boxes exactly (theta 0 here, so the tree adds no error); the Ewald
    correction adds the rest from the box's moments to hexadecapole, an expansion whose error
    falls as (box radius / distance of the first image left out)^5: about 7e-3 G m^2/a^2 at
    replicas 1, 6e-5 at 2, 8e-6 at 3 (measured). Checked: the residual force falls by more than
    5 times per replica and is below 1e-4 at replicas 2; the sc lattice energy matches the
    known constant within 1e-5 (relative) at replicas 2."""
    notes = []
    for kind, n in (("sc", 4), ("bcc", 3)):
        residual = []
        for replicas in (1, 2, 3):
            r = pkdtest.run(LATTICE.format(kind=kind, n=n, theta=0, replicas=replicas),
                            f"gravity/ewald_{kind}_r{replicas}")
            residual.append(max(abs(r["fxmax"]), abs(r["fxmin"]), abs(r["fzmax"])))
            if kind == "sc" and replicas == 2:
                per_atom = r["energy"] / r["natoms"]
                pkdtest.assert_close(per_atom, SC_CONSTANT, 1e-5, "sc lattice energy per atom")
                notes.append(f"sc E/N = {per_atom:.7f}")
        assert residual[1] < 1e-4, f"{kind}: residual force {residual[1]:.3g} at replicas 2"
        assert residual[0] > 5 * residual[1] > 25 * residual[2], f"{kind}: residuals {residual}"
        notes.append(f"{kind} residual force " + " / ".join(f"{f:.1g}" for f in residual))
    return "; ".join(notes)



# ---- softened pair forces (spline, Plummer, eps radius) against the kernel's density -----

def spline_pair(r, h):
    """Acceleration factor f (a = f * (x_j - x_i) per unit G m_j) and potential of the spline
    softening with h = eps_ij, from its density alone: the cubic spline of Monaghan & Lattanzio
    (1985) with support 2h, W(u) = (1 - 3/2 u^2 + 3/4 u^3) / (pi h^3) for u = r/h < 1,
    (2 - u)^3 / (4 pi h^3) for 1 <= u < 2, 0 beyond (Hernquist & Katz 1989, the kernel
    docs/fix_gravity_tree.md names: Newtonian beyond 2 eps; not GADGET's convention, whose
    support is 2.8 eps). Mass inside r and the potential by Gauss-Legendre quadrature (exact on
    these polynomials), so no coefficient of the plugin's closed form is used."""
    def density(s):
        u = s / h
        return np.where(u < 1, 1 - 1.5 * u**2 + 0.75 * u**3, np.where(u < 2, 0.25 * (2 - u) ** 3, 0.0)) \
            / (math.pi * h**3)
    nodes, weights = np.polynomial.legendre.leggauss(16)

    def integral(fn, a, b):    # piecewise over the kernel's pieces [0, h], [h, 2h]
        total = 0.0
        for lo, hi in ((0.0, h), (h, 2 * h)):
            lo, hi = max(lo, a), min(hi, b)
            if hi > lo:
                s = 0.5 * (hi - lo) * nodes + 0.5 * (hi + lo)
                total += 0.5 * (hi - lo) * (weights * fn(s)).sum()
        return total
    mass = integral(lambda s: 4 * math.pi * s**2 * density(s), 0.0, r)
    outer = integral(lambda s: 4 * math.pi * s * density(s), r, 2 * h)
    return mass / r**3, -mass / r - outer


PAIR_DECK = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
region box block -1 1 -1 1 -1 1
create_box 1 box
create_atoms 1 single -0.1 0 0
create_atoms 1 single 0.1 0 0
set atom 1 diameter {d1}
set atom 2 diameter {d2}
set atom 1 mass 1.5
set atom 2 mass 0.7
fix g all gravity/tree {args}
thermo_style custom step f_g
"""


def test_softened_pair_forces_against_kernel():
    """Two atoms (masses 1.5 and 0.7, radii 0.03 and 0.05) at separations r inside, at and
    beyond the softening, against the kernels written here: `softening spline eps radius`
    (h = eps_ij = (R1 + R2)/2 = 0.04, Newtonian from 2h = R1 + R2, the contact distance),
    `softening spline eps 0.04` (the same h from the global eps) and `softening plummer eps
    radius` (phi = -G m / sqrt(r^2 + h^2)): the force on each atom along the line and the energy
    m1 m2 phi. At theta 0 in double: 1e-12 relative (measured 2e-15, Plummer 5e-14); at theta
    0.7 the pair is evaluated in single precision (docs "Precision"): 1e-6 (measured 3e-7; it
    was 2e-6 near r = 2h before the spline's outer piece was written in 2 - r/h, whose
    expansion in r/h cancelled 40-fold there). On 2 ranks the
    box is split at x = 0 and each atom is the other rank's, imported with its softening."""
    h = 0.04
    us = (0.25, 0.5, 0.9, 1.0, 1.1, 1.5, 1.9, 2.0, 2.1, 3.0)
    kernels = {"spline": spline_pair,
               "plummer": lambda r, h: ((r * r + h * h) ** -1.5, -(r * r + h * h) ** -0.5),
               "none": lambda r, h: (r**-3, -1.0 / r)}
    worst = {}
    for soft, eps, theta, nprocs in (("spline", "radius", 0, 1), ("spline", "radius", 0.7, 2),
                                     ("spline", h, 0, 2), ("plummer", "radius", 0, 1),
                                     ("plummer", "radius", 0.7, 2)):
        body = "".join(f"set atom 1 x {-0.5 * u * h!r}\nset atom 2 x {0.5 * u * h!r}\nrun 0\n"
                       f'print "PKD f1_{k} $(fx[1]:%.17g)"\nprint "PKD f2_{k} $(fx[2]:%.17g)"\n'
                       f'print "PKD e_{k} $(f_g:%.17g)"\n'
                       for k, u in enumerate(us))
        deck = PAIR_DECK.format(d1=0.06, d2=0.1,
                                args=f"theta {theta} softening {soft} eps {eps}") + body
        r = pkdtest.run(deck, f"gravity/pair_{soft}_{eps}_t{theta}_np{nprocs}", nprocs=nprocs)
        tol = 1e-12 if theta == 0 else 1e-6
        key = f"{soft} eps {eps} theta {theta} np {nprocs}"
        worst[key] = 0.0
        for k, u in enumerate(us):
            f, phi = kernels[soft](u * h, h)
            want = 1.5 * 0.7 * f * u * h           # atom 1 pulled in +x, atom 2 in -x
            for got, sign in ((r[f"f1_{k}"], 1), (r[f"f2_{k}"], -1)):
                worst[key] = max(worst[key], pkdtest.assert_close(
                    got, sign * want, tol, f"{key}: force at r = {u} h"))
            worst[key] = max(worst[key], pkdtest.assert_close(
                r[f"e_{k}"], 1.5 * 0.7 * phi, tol, f"{key}: energy at r = {u} h"))
    # the reference: Newtonian from 2h on (all the mass inside), softer inside
    newton = kernels["none"]
    assert abs(spline_pair(2 * h, h)[0] / newton(2 * h, h)[0] - 1) < 1e-14
    assert abs(spline_pair(2 * h, h)[1] / newton(2 * h, h)[1] - 1) < 1e-14
    assert spline_pair(h, h)[0] < 0.75 * newton(h, h)[0]
    return "largest relative deviation: " + "; ".join(f"{k}: {v:.1g}" for k, v in worst.items())


# ---- periodic Ewald against an independent numpy Ewald sum, 1 and 2 ranks ----------------

def numpy_ewald(x, m, L, G=1.0, alpha=None, nreal=3, kmax=10):
    """The periodic sum with a neutralising background by the textbook Ewald split (real-space
    erfc sum over (2 nreal + 1)^3 images, reciprocal sum over |k_i| <= kmax, self and
    background terms), for a cube of side L: accelerations and potentials. Independent of the
    plugin's method (tree of images + a multipole expansion of the far images)."""
    alpha = alpha or 5.0 / L
    V = L**3
    erfc = np.vectorize(math.erfc)
    n = range(-nreal, nreal + 1)
    shifts = np.array([(a, b, c) for a in n for b in n for c in n], float) * L
    acc, pot = np.zeros((len(x), 3)), np.zeros(len(x))
    for i in range(len(x)):
        d = x[None, :, :] - x[i] + shifts[:, None, :]          # x_j + image - x_i
        r = np.sqrt((d**2).sum(-1))
        far = r > 0
        r = np.where(far, r, 1.0)
        g = np.where(far, (erfc(alpha * r) + 2 * alpha * r / math.sqrt(math.pi) *
                           np.exp(-(alpha * r) ** 2)) / r**3, 0.0)
        acc[i] = G * (m[None, :, None] * d * g[:, :, None]).sum((0, 1))
        pot[i] = -G * (m[None, :] * np.where(far, erfc(alpha * r) / r, 0.0)).sum()
    k = range(-kmax, kmax + 1)
    ks = np.array([(a, b, c) for a in k for b in k for c in k if (a, b, c) != (0, 0, 0)],
                  float) * 2 * math.pi / L
    k2 = (ks**2).sum(1)
    w = 4 * math.pi / V * np.exp(-k2 / (4 * alpha**2)) / k2
    phase = x @ ks.T
    C, S = m @ np.cos(phase), m @ np.sin(phase)
    # sum_j m_j sin(k.(x_i - x_j)) and cos(...)
    sin_ij = np.sin(phase) * C - np.cos(phase) * S
    cos_ij = np.cos(phase) * C + np.sin(phase) * S
    acc -= G * (sin_ij * w) @ ks
    pot -= G * (cos_ij * w).sum(1)
    pot += G * m * 2 * alpha / math.sqrt(math.pi)              # the self term's image sum
    pot += G * m.sum() * math.pi / (alpha**2 * V)              # the uniform background
    return acc, pot


def spheres_data(x, m, L, diameter=0.01, radii=None):
    """A data file of atom_style sphere atoms (IDs 1..N in the given order) in the box
    [0, L]^3, masses m (through the density)."""
    N = len(x)
    d = np.full(N, diameter) if radii is None else 2 * np.asarray(radii)
    lines = ["pkddem gravity test", "", f"{N} atoms", "1 atom types",
             f"0 {L!r} xlo xhi", f"0 {L!r} ylo yhi", f"0 {L!r} zlo zhi", "", "Atoms # sphere", ""]
    lines += [f"{k + 1} 1 {float(d[k])!r} {float(m[k] / (math.pi / 6 * d[k] ** 3))!r} "
              f"{float(x[k, 0])!r} {float(x[k, 1])!r} {float(x[k, 2])!r}" for k in range(N)]
    return "\n".join(lines) + "\n"


DATA_FORCES = """\
units lj
atom_style sphere
atom_modify map array
boundary {boundary}
read_data atoms.data
fix g all gravity/tree {args}
thermo_style custom step f_g
run 0
print "PKD energy $(f_g:%.17g)"
write_dump all custom forces.dump id x y z mass fx fy fz modify format float %.17g
"""


def data_forces(name, data, args, boundary="p p p", nprocs=1):
    """x, m, forces (rows in atom ID order) and the total energy of `data` with fix gravity/tree
    `args`, at run 0."""
    r = pkdtest.run(DATA_FORCES.format(boundary=boundary, args=args), name, nprocs=nprocs,
                    files={"atoms.data": data})
    atoms = pkdtest.read_atoms(r.workdir / "forces.dump")
    a = np.array([[atoms[i][c] for c in ("x", "y", "z", "mass", "fx", "fy", "fz")]
                  for i in sorted(atoms)])
    return a[:, :3], a[:, 3], a[:, 4:7], r["energy"]


def test_periodic_ewald_against_numpy_ewald_1_and_2_ranks():
    """16 atoms of unequal masses at random in a periodic unit cube, theta 0 (the tree adds no
    error), against numpy_ewald. The reference is checked first: two Ewald splits (alpha 5
    and 4) agree to 1e-12, and on a simple cubic lattice it gives zero force and the known
    energy per atom +1.4186487 G m^2/a. The plugin's error is its expansion of the images
    beyond `replicas` (docs/fix_gravity_tree.md): measured max |df| / max |f| 2.7e-4, 1.8e-6,
    3.8e-7 at replicas 1, 2, 3, energy 1.3e-4, 8.7e-7, 2.8e-7 (relative); asserted: 3e-6 and
    1e-6 at replicas 3, and the error falling with replicas (10 times from 1 to 2, 2 times from
    2 to 3). 2 ranks (the box split in x; each rank walks the other's locally essential tree
    under every image shift, and the Ewald correction uses the summed moments of both ranks)
    give the 1-rank forces to 1e-12 of the largest (double precision throughout at theta 0: the
    same pair terms summed in another order, ~1e-16 times the image terms' cancellation;
    measured 4e-16), and the same agreement with the reference."""
    # the reference on a simple cubic lattice (2 x 2 x 2 atoms, spacing 1)
    g = np.arange(2.0)
    lattice = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    lat_acc, lat_pot = numpy_ewald(lattice, np.ones(8), 2.0)
    assert np.abs(lat_acc).max() < 1e-12, f"numpy Ewald: lattice force {np.abs(lat_acc).max():.3g}"
    pkdtest.assert_close(0.5 * lat_pot.mean(), SC_CONSTANT, 1e-6, "numpy Ewald: sc lattice E/N")
    rng = np.random.default_rng(3)
    x0, m0 = rng.random((16, 3)), 0.5 + rng.random(16)
    data = spheres_data(x0, m0, 1.0)
    results = {}
    for replicas, nprocs in ((1, 1), (2, 1), (3, 1), (2, 2), (3, 2)):
        results[replicas, nprocs] = data_forces(
            f"gravity/ewald_random_r{replicas}_np{nprocs}", data,
            f"theta 0 periodic ewald replicas {replicas}", nprocs=nprocs)
    x, m = results[3, 1][0], results[3, 1][1]
    acc, pot = numpy_ewald(x, m, 1.0)
    acc2, _ = numpy_ewald(x, m, 1.0, alpha=4.0, nreal=4, kmax=12)
    assert np.abs(acc - acc2).max() < 1e-12 * np.abs(acc).max(), "numpy Ewald depends on alpha"
    exact, energy = m[:, None] * acc, 0.5 * (m * pot).sum()
    scale = np.abs(exact).max()
    err = {key: np.abs(f - exact).max() / scale for key, (_, _, f, _) in results.items()}
    e_err = {key: abs(e / energy - 1) for key, (_, _, _, e) in results.items()}
    assert err[3, 1] < 3e-6 and e_err[3, 1] < 1e-6, \
        f"replicas 3: force error {err[3, 1]:.3g}, energy error {e_err[3, 1]:.3g}"
    assert err[1, 1] > 10 * err[2, 1] > 20 * err[3, 1], \
        f"force error does not fall with replicas: {err[1, 1]:.3g} {err[2, 1]:.3g} {err[3, 1]:.3g}"
    for replicas in (2, 3):
        d = np.abs(results[replicas, 2][2] - results[replicas, 1][2]).max() / scale
        de = abs(results[replicas, 2][3] / results[replicas, 1][3] - 1)
        assert d < 1e-12 and de < 1e-12, \
            f"replicas {replicas}: 2 ranks differ from 1 by {d:.3g} (forces), {de:.3g} (energy)"
    return (f"vs numpy Ewald, max force error at replicas 1/2/3: {err[1, 1]:.2g} / "
            f"{err[2, 1]:.2g} / {err[3, 1]:.2g}, energy {e_err[1, 1]:.2g} / {e_err[2, 1]:.2g} / "
            f"{e_err[3, 1]:.2g}; 2 ranks vs 1 at replicas 3: {d:.2g}")


# ---- 1 vs 2 ranks per atom at theta > 0 --------------------------------------------------

def test_ranks_agree_per_atom_as_theta_falls():
    """Per atom, 1 vs 2 ranks at the same theta. The two walks differ: each rank builds its own
    tree (cells split at other places) and imports the other's locally essential tree, so the
    cells used, and so the multipole error, differ by decomposition: the 1-vs-2 difference is
    of the tree error's order, not round-off (docs/fix_gravity_tree.md, "Parallel"); measured,
    it is about sqrt(e1^2 + e2^2), the difference of two uncorrelated errors e1 and e2. What
    must hold: the 2-rank error is no worse than the 1-rank one (3 e1 + 1e-5: which cells are
    used changes, not their accuracy; at theta 0.4 one rank uses no cell at all, e1 = 2.4e-7,
    while two use a few, e2 = 4.2e-6), and the difference falls with theta as the errors do,
    down to the single-precision floor of the particle terms (~2e-7, docs "Precision") where
    both walks are all but direct. Measured (rms of |f1 - f2| / |f_exact|): open 300-atom
    cluster, theta 0.9 / 0.6 / 0.4 / 0.2: 1.2e-3 / 9.6e-5 / 4.2e-6 / 3.5e-7; periodic 200
    atoms (replicas 2), theta 0.7 / 0.5 / 0.2: 2.6e-3 / 7.2e-4 / 3.2e-6. Asserted: each step
    down in theta cuts the difference by 3 times or more, and at theta 0.2 it is below 1e-6
    (open) and 1e-5 (periodic, whose forces are small sums of large image terms)."""
    notes = []
    # open: the 300-atom cluster, atoms matched by position (create_atoms numbers by rank)
    exact = None
    diffs = []
    for theta in (0.9, 0.6, 0.4, 0.2):
        _, one = forces_at_run0(f"gravity/ranks_t{theta}_np1", f"gravity/tree theta {theta}")
        _, two = forces_at_run0(f"gravity/ranks_t{theta}_np2", f"gravity/tree theta {theta}",
                                nprocs=2)
        if exact is None:
            acc, _ = direct_sum(one[:, :3], one[:, 3])
            exact = one[:, 3:4] * acc
        diffs.append(rank_check(theta, one[:, 4:7], two[:, 4:7], exact, notes, "open"))
    assert all(a > 3 * b for a, b in zip(diffs, diffs[1:])), f"open: differences {diffs}"
    assert diffs[-1] < 1e-6, f"open, theta 0.2: 1 vs 2 ranks differ by {diffs[-1]:.3g}"
    # periodic: 200 atoms from a data file (the same IDs on any number of ranks)
    rng = np.random.default_rng(5)
    data = spheres_data(rng.random((200, 3)), 0.5 + rng.random(200), 1.0)
    pdiffs = []
    for theta in (0.7, 0.5, 0.2):
        args = f"theta {theta} periodic ewald replicas 2"
        x, m, f1, _ = data_forces(f"gravity/ranks_periodic_t{theta}_np1", data, args)
        _, _, f2, _ = data_forces(f"gravity/ranks_periodic_t{theta}_np2", data, args, nprocs=2)
        if theta == 0.7:
            acc, _ = numpy_ewald(x, m, 1.0)
            pexact = m[:, None] * acc
        pdiffs.append(rank_check(theta, f1, f2, pexact, notes, "periodic"))
    assert all(a > 3 * b for a, b in zip(pdiffs, pdiffs[1:])), f"periodic: differences {pdiffs}"
    assert pdiffs[-1] < 1e-5, f"periodic, theta 0.2: 1 vs 2 ranks differ by {pdiffs[-1]:.3g}"
    return "; ".join(notes)


def rank_check(theta, f1, f2, exact, notes, kind):
    """rms relative 1-rank error, 2-rank error and 1-vs-2 difference; asserts that 2 ranks are
    no less accurate than 1 (test_ranks_agree_per_atom_as_theta_falls) and returns the
    difference."""
    rel = lambda d: float(np.sqrt(((d**2).sum(1) / (exact**2).sum(1)).mean()))
    e1, e2, d12 = rel(f1 - exact), rel(f2 - exact), rel(f1 - f2)
    notes.append(f"{kind} theta {theta}: errors {e1:.2g} / {e2:.2g}, 1 vs 2 ranks {d12:.2g}")
    assert e2 <= 3 * e1 + 1e-5, f"{kind} theta {theta}: 2-rank error {e2:.3g} vs 1-rank {e1:.3g}"
    return d12


RESTART_HEAD = CLUSTER.replace("set type 1 diameter 0.01", "set type 1 diameter 0.05").replace(
    "boundary f f f", "boundary m m m") + """\
velocity all create 0.1 5501 loop geom
"""
RESTART_FIX = """\
fix g all gravity/tree theta 0.6 softening spline eps 0.05
fix move all nve
timestep 0.002
"""


def test_restart_round_trip():
    """2N steps in one run vs N steps, write_restart, a new process with read_restart and N
    more: the fix keeps no state beyond the positions, so the runs agree to round-off."""
    n = 200
    full = pkdtest.run(RESTART_HEAD + RESTART_FIX + f"run {2 * n}\n"
                       "write_dump all custom final.dump id x y z vx vy vz modify format float %.17g\n",
                       "gravity/restart_full")
    pkdtest.run(RESTART_HEAD + RESTART_FIX + f"run {n}\nwrite_restart half.restart\n",
                "gravity/restart_half")
    half = Path(pkdtest.WORK / "gravity/restart_half/half.restart")
    second = pkdtest.run(f"read_restart {half}\n" + RESTART_FIX + f"run {n}\n"
                         "write_dump all custom final.dump id x y z vx vy vz modify format float %.17g\n",
                         "gravity/restart_second")
    _, a = atoms_array(full.workdir / "final.dump", ["x", "y", "z", "vx", "vy", "vz"])
    _, b = atoms_array(second.workdir / "final.dump", ["x", "y", "z", "vx", "vy", "vz"])
    d = np.abs(a - b).max()
    assert d < 1e-12, f"restart changed the trajectory by {d:.3g}"
    return f"largest difference {d:.2g}"


BAD_BASE = CLUSTER + "{extra}\nfix g all gravity/tree {args}\nrun 0\n"
PERIODIC = CLUSTER.replace("boundary f f f", "boundary p p p")
BAD_CASES = [
    ("theta_negative", "theta -0.1", ["theta", "-0.1"]),
    ("theta_word", "theta big", ["big"]),
    ("order_high", "order 5", ["order", "5"]),
    ("order_negative", "order -1", ["order", "-1"]),
    ("eps_negative", "softening plummer eps -1", ["eps", "-1"]),
    ("softening_unknown", "softening gauss eps 0.1", ["softening", "gauss"]),
    ("softening_without_eps", "softening spline", ["eps"]),
    ("eps_without_softening", "eps 0.1", ["eps", "softening"]),
    ("bucket_zero", "bucket 0", ["bucket", "0"]),
    ("periodic_word", "periodic yes", ["periodic", "yes"]),
    ("ewald_open_box", "periodic ewald", ["periodic", "x, y and z"]),
    ("G_negative", "G -1", ["G", "-1"]),
    ("unknown_keyword", "opening 0.5", ["opening"]),
    ("missing_value", "theta", ["theta", "value"]),
]


def test_malformed_commands_fail_with_message():
    cases = [(name, BAD_BASE.format(extra="", args=args), expected)
             for name, args, expected in BAD_CASES]
    cases += [
        ("periodic_box_without_ewald", PERIODIC + "fix g all gravity/tree\nrun 0\n",
         ["periodic ewald"]),
        ("partly_periodic_ewald",
         CLUSTER.replace("boundary f f f", "boundary p p f") +
         "fix g all gravity/tree periodic ewald\nrun 0\n", ["x, y and z"]),
        ("metal_units_without_G", CLUSTER.replace("units lj", "units metal") +
         "fix g all gravity/tree\nrun 0\n", ["G", "metal"]),
        ("eps_radius_atomic", CLUSTER.replace("atom_style sphere", "atom_style atomic")
         .replace("set type 1 diameter 0.01\n", "mass 1 1.0\n")
         .replace("set group all mass v_m\n", "") +
         "fix g all gravity/tree softening plummer eps radius\nrun 0\n", ["radius"]),
    ]
    assert len(cases) >= 10
    pkdtest.malformed_decks_fail(cases, "gravity/bad")
    return f"{len(cases)} malformed commands each failed with a message"


if __name__ == "__main__":
    pkdtest.main([test_theta0_equals_direct_sum, test_plummer_softening_theta0,
                  test_tree_error_and_ranks, test_two_body_orbit_energy, test_ewald_lattice,
                  test_softened_pair_forces_against_kernel,
                  test_periodic_ewald_against_numpy_ewald_1_and_2_ranks,
                  test_ranks_agree_per_atom_as_theta_falls, test_restart_round_trip, test_malformed_commands_fail_with_message])
