"""examples/sampler (Hayabusa 2 sampler impacts, S14), reduced: a bed of about 1100 glass beads
of 5 mm hit at 11 m/s by a free rigid cone, disk and sphere (fix rigid single, clumps of
spheres), in 1 g and 1e-5 g, and the flight-like 300 m/s shot into a bed under a sampler horn.
Checks mass conservation, the projectile-plus-grains momentum balance, the largest overlap, the
timestep check, and the shape ordering within the seed-to-seed scatter measured in
examples/sampler/README.md (under a minute serial on an idle core, 3-4 when the machine is
shared)."""

import functools
import math
import re
import shutil
from pathlib import Path

import pkdtest

SAMPLER = pkdtest.ROOT / "examples" / "sampler"
WORK = pkdtest.WORK / "sampler"
OVERLAP_LIMIT = 0.05      # the decks' overlap/warn, and the bound stated in the README
# seed-to-seed scatter (standard deviation) of the ejected mass, 5 mm beds, 20 ms, pooled over
# the eight beds per shape of examples/sampler/README.md
SCATTER = 1.44e-3         # kg
# The shape ordering is a property of the mean over beds: a single bed can reverse it, and any
# change in round-off (another compiler, another order of summing the contact forces) gives
# another packing, as another seed does. Over the README's eight beds the cone's lead is within
# the scatter (+1.2 standard errors over the disk, -0.2 over the sphere), so the test asks only
# that on the mean of three beds, whose difference between two shapes scatters by
# SCATTER * sqrt(2 / 3) = 1.2 g, the cone is not below the others by more than 2 of that: a cone
# that ejected clearly less fails it.
ORDER_SEEDS = (4821, 1234, 777)
ORDER_TOL = 2 * SCATTER * (2 / len(ORDER_SEEDS)) ** 0.5


def deck(name, **variables):
    """The example deck with its index variables set first (an index variable keeps its
    first value)."""
    head = "".join(f"variable {k} index {v}\n" for k, v in variables.items())
    return head + (SAMPLER / name).read_text()


def run(name, label, **variables):
    WORK.mkdir(parents=True, exist_ok=True)
    # the impact decks read the target's restart file from their folder
    for f in WORK.glob("target.*.restart"):
        dest = WORK / label / f.name
        dest.parent.mkdir(parents=True, exist_ok=True)
        if not dest.exists():
            shutil.copy(f, dest)
    # no trajectory dumps (test_visualize checks them)
    return pkdtest.run(deck(name, traj_frames=0, **variables), f"sampler/{label}", nprocs=1,
                       timeout=600)


@functools.lru_cache(maxsize=None)
def target(**variables):
    r = run("in.target", "target_" + "_".join(f"{k}{v}" for k, v in sorted(variables.items())),
            **variables)
    for f in r.workdir.glob("target.*.restart"):
        shutil.copy(f, WORK / f.name)
    return r


@functools.lru_cache(maxsize=None)
def impact(shape, gscale=1.0, seed=4821):
    if seed == 4821:
        target()    # (the deck's default seed: the bed the other cases use)
    else:
        target(seed=seed)
    label = f"impact_{shape}_g{gscale}" + ("" if seed == 4821 else f"_s{seed}")
    return run("in.impact", label, shape=shape, gscale=gscale, tend=0.02, tag=label, seed=seed)


def max_overlap(path):
    vals = [float(line.split()[1]) for line in Path(path).read_text().splitlines()
            if line and not line.startswith("#")]
    return max(vals)


def warnings(r, word):
    return [line for line in r.output.splitlines() if "WARNING" in line and word in line]


def check_run(r, overlap_file):
    """mass, momentum, overlap and timestep checks common to every scene."""
    m0, mnow = r["mass_initial"], r["mass_now"]
    assert abs(mnow - m0) < 1e-12 * m0, (m0, mnow)          # no grain lost or added
    if "mass_left" in r.values:                               # ejected + remaining = initial
        assert r["grains_now"] == r["grains_initial"]
        assert abs(r["mass_left"] + r["mass_out"] - m0) < 1e-12 * m0
        assert r["mass_ejected"] <= r["mass_out"] + 1e-12
    # projectile + grains - initial = impulse of walls and gravity: the deck sums the walls'
    # force every step as velocity Verlet applies it, h (F_0/2 + F_1 + ... + F_n/2), with F_0
    # the walls' force at the run's setup, so what is left is the round-off of those sums:
    # measured 3e-13 to 2.8e-12 of the projectile's momentum over 40,000 steps (1e-14 over
    # 10,000), and 2e-11 bounds it. (F_0 taken from an earlier run 0 with other coefficients or
    # another timestep left 4e-8 at en 0.5, 3e-9 at mus 0.1: examples/sampler/README.md.)
    assert abs(r["dP"]) < 2e-11 * abs(r["P0proj"]), (r["dP"], r["P0proj"])
    omax = max_overlap(overlap_file)
    assert omax < OVERLAP_LIMIT, omax
    assert not warnings(r, "overlap"), warnings(r, "overlap")
    assert not warnings(r, "timestep"), warnings(r, "timestep")
    return omax


def target_bed_is_settled_and_level():
    r = target()
    # 1100 beads of 5 mm, packed between random loose and close packing (wall effects of a
    # container 14 d across lower it), struck level with the rim, at rest, weighing m g
    assert 900 < r["grains"] < 1400, r["grains"]
    assert 0.45 < r["packing"] < 0.64, r["packing"]
    assert r["ke"] < 1e-5 * r["mass"] * 9.81 * 0.035, r["ke"]
    assert abs(-r["weight"] - r["mass"] * 9.81) < 0.05 * r["mass"] * 9.81, (r["weight"], r["mass"])
    assert r["bedtop"] < 0.035 + 0.0026, r["bedtop"]
    return f"{r['grains']:.0f} grains, packing {r['packing']:.3f}, weight {-r['weight']:.3f} N"


def _impact_case(shape):
    r = impact(shape)
    omax = check_run(r, r.workdir / f"overlap.impact_{shape}_g1.0.dat")
    # the projectile was slowed by the grains (to below a fifth of its speed in 20 ms)
    assert abs(r["vproj"]) < 0.2 * 11, r["vproj"]
    assert r["mass_ejected"] > 0, r["mass_ejected"]
    return f"ejected {r['mass_ejected'] * 1000:.2f} g, max overlap {omax:.4f}, " \
           f"momentum residual {abs(r['dP'] / r['P0proj']):.1e}"


def cone60_impact_conserves_mass_and_momentum():
    return _impact_case("cone60")


def disk_impact_conserves_mass_and_momentum():
    return _impact_case("disk")


def sphere_impact_conserves_mass_and_momentum():
    return _impact_case("sphere")


def cone_ejects_no_less_than_disk_and_sphere():
    shapes = ("cone60", "disk", "sphere")
    ej = {s: [impact(s, seed=seed)["mass_ejected"] for seed in ORDER_SEEDS] for s in shapes}
    mean = {s: sum(v) / len(v) for s, v in ej.items()}
    for other in ("disk", "sphere"):
        assert mean["cone60"] > mean[other] - ORDER_TOL, (ej, ORDER_TOL)
    return "mean of beds " + ", ".join(map(str, ORDER_SEEDS)) + ": " + ", ".join(
        f"{s} {mean[s] * 1000:.2f} g ({' '.join(f'{m * 1000:.1f}' for m in ej[s])})"
        for s in shapes)


def momentum_is_kept_at_en_05_and_mus_01():
    """The balance with coefficients other than the material's (en 0.5, mus 0.1: the deck's
    pair_coeff then differs from the one its first run 0 used), 5 ms of the cone's impact."""
    target()
    notes = []
    for label, values in (("en05", {"en": 0.5}), ("mus01", {"mus": 0.1})):
        r = run("in.impact", f"impact_cone60_{label}", shape="cone60", tend=0.005,
                tag=f"impact_cone60_{label}", seed=4821, **values)
        assert abs(r["dP"]) < 2e-11 * abs(r["P0proj"]), (label, r["dP"], r["P0proj"])
        assert abs(r["Px"]) < 2e-11 * abs(r["P0proj"]), (label, r["Px"], r["P0proj"])
        notes.append(f"{label}: {abs(r['dP'] / r['P0proj']):.1e}")
    return "momentum residual " + ", ".join(notes)


def microgravity_ejects_more():
    r1, r5 = impact("cone60"), impact("cone60", 1e-5)
    check_run(r5, r5.workdir / "overlap.impact_cone60_g1e-05.dat")
    assert r5["mass_ejected"] > r1["mass_ejected"] + 2 * SCATTER, \
        (r5["mass_ejected"], r1["mass_ejected"])
    return f"1e-5 g {r5['mass_ejected'] * 1000:.2f} g against 1 g {r1['mass_ejected'] * 1000:.2f} g"


def horn_shot_at_300_m_per_s():
    t = target(v=300, Rc=0.04, Hc=0.05)
    assert t["ke"] < 1e-6, t["ke"]                       # the stiffened bed is at rest
    r = run("in.horn", "horn", tend=0.0003, tag="horn")
    omax = check_run(r, r.workdir / "overlap.horn.horn.dat")
    # kn from the kinetic rule for 300 m/s and 3% of the radius; h = tau/30
    assert abs(r["kn"] - 1.6362e-4 * (300 / (0.03 * 0.0025)) ** 2) < 1e-3 * r["kn"]
    assert abs(r["dt"] - r["tau"] / 30) < 1e-9 * r["dt"]
    assert r["mass_in_horn"] > 0, r["mass_in_horn"]
    return f"{r['mass_in_horn'] * 1000:.2f} g in the horn after 0.3 ms, max overlap {omax:.4f}"


def _horn_stl(sides=256):
    """The horn of in.horn (Rh 0.03 m, Lh 0.1 m) as make_horn_stl.py writes it, in WORK."""
    import sys
    sys.path.insert(0, str(SAMPLER))
    import make_horn_stl
    WORK.mkdir(parents=True, exist_ok=True)
    path = WORK / make_horn_stl.default_name(0.03, 0.1, sides)
    make_horn_stl.write_horn_stl(path, 0.03, 0.1, sides)
    return path, make_horn_stl.faceting_error(0.03, sides)


def horn_mesh_presses_as_the_analytic_horn():
    """A 5 mm grain pressed 10 um into the horn's wall from inside (at rest: spring only), at
    angles on a facet's edge, mid-facet and between, and heights inside a ring of facets and on
    a ring's edge: the STL mesh of make_horn_stl.py (256 sides) pushes it as the analytic
    cylinder-finite does, to kn times the faceting error Rh (1 - cos(pi/256)) = 2.3 um in
    magnitude (a quarter of the force: the check sees an error of that size) and pi/256 in
    direction."""
    stl, err = _horn_stl()
    rh, rad, kn, delta = 0.03, 0.0025, 1.0e5, 1.0e-5
    # (a fraction of a facet's angle, z): z = 0.002 is a ring's edge, z = 0.05 the rim; (0,
    # 0.002) and (0, 0.05) are vertices where a ring's edge meets the edge between two sides
    # (both ring edges there touch the grain: one smooth surface, one contact)
    spots = [(0.0, 0.0), (0.5, 0.0), (0.3, 0.0), (0.5, 0.002), (0.3, 0.002), (0.0, 0.002),
             (0.0, 0.05)]
    body = ""
    for k, (phi_frac, z) in enumerate(spots):
        phi = 2 * math.pi / 256 * phi_frac
        rc = rh - rad + delta
        body += (f"set atom 1 x {rc * math.cos(phi)!r} y {rc * math.sin(phi)!r} z {z!r}\n"
                 "run 0 post no\n" +
                 "".join(f'print "PKD f{k}_{c} $(f_horn[{c + 1}]:%.17g)"\n' for c in range(3)))
    forces = {}
    for kind, wall in (("analytic", "cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.03 "
                                    "length 0.1"),
                       ("mesh", f"stl {stl}")):
        deck = ("units si\natom_style sphere\nboundary f f f\ncomm_modify vel yes\n"
                "region box block -0.04 0.04 -0.04 0.04 -0.06 0.06\ncreate_box 1 box\n"
                "create_atoms 1 single 0 0 0 units box\n"
                "set atom 1 diameter 0.005 density 2500\n"
                f"pair_style ssdem\npair_coeff * * kn {kn!r} en 0.5 et 0.5 mus 0.4\n"
                f"fix horn all wall/pkd {wall}\nfix move all nve/sphere\ntimestep 1e-7\n"
                + body)
        r = pkdtest.run(deck, f"sampler/horn_press_{kind}", timeout=120)
        forces[kind] = [[r[f"f{k}_{c}"] for c in range(3)] for k in range(len(spots))]
    worst_mag = worst_ang = 0.0
    for k, spot in enumerate(spots):
        fa, fm = forces["analytic"][k], forces["mesh"][k]
        na, nm = pkdtest.norm(fa), pkdtest.norm(fm)
        assert abs(na - kn * delta) < 1e-6 * kn * delta, (spot, fa)     # the analytic horn
        assert abs(nm - na) <= kn * err * 1.01, (spot, fm, fa, kn * err)
        ang = math.acos(min(1.0, pkdtest.dot(fa, fm) / (na * nm)))
        assert ang <= math.pi / 256 * 1.01, (spot, ang)
        worst_mag, worst_ang = max(worst_mag, abs(nm - na) / na), max(worst_ang, ang)
    return (f"largest force difference {worst_mag:.3f} of kn delta (bound {err / delta:.3f}), "
            f"direction {worst_ang:.1e} rad (bound {math.pi / 256:.1e})")


def horn_shot_with_the_mesh_horn():
    """in.horn with horn_mesh: the shot runs with the STL horn and keeps its balances."""
    target(v=300, Rc=0.04, Hc=0.05)
    stl, _ = _horn_stl()
    dest = WORK / "horn_mesh" / stl.name
    dest.parent.mkdir(parents=True, exist_ok=True)
    shutil.copy(stl, dest)
    r = run("in.horn", "horn_mesh", tend=0.0003, tag="horn_mesh", horn_mesh=256)
    omax = check_run(r, r.workdir / "overlap.horn.horn_mesh.dat")
    assert r["mass_in_horn"] > 0, r["mass_in_horn"]
    return (f"{r['mass_in_horn'] * 1000:.2f} g in the mesh horn after 0.3 ms, "
            f"max overlap {omax:.4f}")


if __name__ == "__main__":
    if WORK.exists():
        shutil.rmtree(WORK)
    pkdtest.main([target_bed_is_settled_and_level, cone60_impact_conserves_mass_and_momentum,
                  disk_impact_conserves_mass_and_momentum, sphere_impact_conserves_mass_and_momentum,
                  momentum_is_kept_at_en_05_and_mus_01,
                  cone_ejects_no_less_than_disk_and_sphere, microgravity_ejects_more,
                  horn_shot_at_300_m_per_s, horn_mesh_presses_as_the_analytic_horn,
                  horn_shot_with_the_mesh_horn])
