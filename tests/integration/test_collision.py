"""Head-on collision of two spheres with pair_style ssdem: restitution and contact duration.

While the spheres overlap the normal law is a linear spring-dashpot, F = kn x + Cn dx/dt with
Cn = 2 zeta sqrt(kn mu) (ssdem_contact.h; the force is not clipped at zero). Its exact solution
starting at x = 0 with closing speed v0 is x(t) = v0/wd exp(-zeta w0 t) sin(wd t), so the spheres
separate after exactly tau = pi/wd = pi sqrt(mu/kn)/sqrt(1-zeta^2) with relative speed en*v0.
Whatever the deck measures beyond that is the error of the time integration (velocity Verlet,
fix nve/sphere, the dashpot evaluated with S12's velocity predicted at the force's time) and of
sampling the contact at steps, which must vanish as h -> 0."""

import math

import numpy as np

import pkdtest

DENSITY = 2500.0    # kg/m^3, glass
KN = 1.0e4          # N/m
V0 = 0.2            # m/s closing speed: peak overlap v0 sqrt(mu/kn) ~ 1.5% of R, below the 3% alarm


def mass(r):
    return DENSITY * 4.0 / 3.0 * math.pi * r**3    # as LAMMPS' "set density" for a 3d sphere


def contact_time(en, mu, kn=KN):
    return pkdtest.contact_time(kn, en, mu)


# the two spheres and their contact law, then the run (apart, so that a restart file can
# come between them)
DECK_ATOMS = pkdtest.SPHERES_HEAD + """region box block -0.2 0.2 -0.2 0.2 -0.2 0.2
create_box 1 box
create_atoms 1 single {x1:.17g} 0 0
create_atoms 1 single {x2:.17g} 0 0
set atom 1 diameter {d1:.17g} density {rho:.17g}
set atom 2 diameter {d2:.17g} density {rho:.17g}
velocity all set 0 0 0
set atom 1 vx {v1:.17g}
set atom 2 vx {v2:.17g}
{pair}"""
SSDEM_PAIR = """pair_style ssdem check no
pair_coeff * * kn {kn:.17g} en {en:.17g} {extra}
"""
DECK_RUN = """neighbor {skin:.17g} bin
fix 1 all nve/sphere
timestep {h:.17g}
variable sep equal x[2]-x[1]
variable t equal step*dt
fix trace all print 1 "${{t}} ${{sep}}" file trace.txt screen no
thermo 0
run {steps}
variable m1 equal mass[1]
variable m2 equal mass[2]
print "PKD v1 $(vx[1]:%.17g)"
print "PKD v2 $(vx[2]:%.17g)"
print "PKD m1 $(v_m1:%.17g)"
print "PKD m2 $(v_m2:%.17g)"
"""
DECK = DECK_ATOMS + DECK_RUN


def collide(name, en, r1=0.01, r2=0.01, steps_per_tau=50.0, nprocs=1, pair=None,
            restart=False):
    """Runs one head-on collision; returns (restitution, measured duration, tau, extra info).
    pair: the pair_style and pair_coeff lines (pair_style ssdem with kn and en by default);
    restart: the spheres and their pair style are written to a restart file, which a second
    deck reads and runs the collision from."""
    m1, m2 = mass(r1), mass(r2)
    mu = m1 * m2 / (m1 + m2)
    tau = contact_time(en, mu)
    h = tau / steps_per_tau
    gap = 0.1 * min(r1, r2)                     # free flight of ~ a few tau before contact
    steps = int(math.ceil((gap / V0 + 2.0 * tau) / h))
    v1 = V0 * m2 / (m1 + m2)                    # zero total momentum, closing speed V0
    v2 = -V0 * m1 / (m1 + m2)
    values = dict(x1=-(r1 + gap / 2), x2=r2 + gap / 2, d1=2 * r1, d2=2 * r2, rho=DENSITY,
                  v1=v1, v2=v2, kn=KN, en=en, skin=0.2 * min(r1, r2), h=h, steps=steps)
    values["pair"] = pair if pair is not None else SSDEM_PAIR.format(kn=KN, en=en, extra="")
    if restart:
        setup = pkdtest.run(DECK_ATOMS.format(**values) + "write_restart spheres.restart\n",
                            name + "_setup", nprocs=nprocs)
        deck = (f"read_restart {setup.workdir / 'spheres.restart'}\ncomm_modify vel yes\n" +
                DECK_RUN.format(**values))
    else:
        deck = DECK.format(**values)
    res = pkdtest.run(deck, name, nprocs=nprocs)
    # the deck's masses are the ones the physics used; the analytic tau must use them too
    m1, m2 = res["m1"], res["m2"]
    mu = m1 * m2 / (m1 + m2)
    tau = contact_time(en, mu)
    e = -(res["v2"] - res["v1"]) / (v2 - v1)

    t, sep = np.loadtxt(res.workdir / "trace.txt", comments="#", unpack=True)
    x = r1 + r2 - sep                           # overlap at each step
    inside = np.nonzero(x > 0.0)[0]
    assert inside.size > 0, "the spheres never touched"
    i, j = inside[0], inside[-1]
    assert np.all(x[i:j + 1] > 0.0), "contact broke and re-formed: not a single collision"
    assert j + 1 < len(x), "still in contact at the end of the run"
    # overlap crosses zero between steps i-1, i (entry) and j, j+1 (exit): interpolate linearly.
    # Before entry the motion is free (exactly linear); at exit |dx/dt| = en v0, so the linear
    # interpolation errs by O(h^2 x''/x'), below 1e-4 tau at h = tau/50.
    t_in = t[i - 1] + (t[i] - t[i - 1]) * (-x[i - 1]) / (x[i] - x[i - 1])
    t_out = t[j] + (t[j + 1] - t[j]) * x[j] / (x[j] - x[j + 1])
    p_final = m1 * res["v1"] + m2 * res["v2"]
    return e, t_out - t_in, tau, {"p_final": p_final, "p_scale": m1 * abs(v1) + m2 * abs(v2)}


def check_collision(name, en, r1=0.01, r2=0.01):
    e, duration, tau, info = collide(name, en, r1, r2)
    # 1%: the requirement. At h = tau/50 the integrator's error in e is measured below it
    # (case_error_against_timestep: 1.6e-3 for en = 0.5, 5e-4 for en = 0.8, falling as h^2).
    # Stronger damping is harder: with the dashpot fed the half-step velocity instead of the
    # predicted one, en = 0.5 comes out 1.5% low at tau/50 and this assertion fails.
    err_e = pkdtest.assert_close(e, en, 0.01, f"restitution, en={en}")
    # 2%: the requirement. The contact is resolved to O(h^2) by interpolating the overlap's
    # zero crossings; what remains is the integrator's error in the contact dynamics (1e-4 of
    # tau at tau/50 as measured; an unresolved contact, counted in whole steps, would err by
    # up to h = 2% of tau, which is why the crossings are interpolated).
    err_t = pkdtest.assert_close(duration, tau, 0.02, f"contact duration, en={en}")
    # momentum: the pair forces are equal and opposite, so the total stays at its initial zero
    # to round-off of the velocities (|p| terms ~ 1e-3 kg m/s, double precision ~ 1e-16 each).
    assert abs(info["p_final"]) <= 1e-12 * info["p_scale"], f"momentum {info['p_final']}"
    return f"e={e:.5f} (err {err_e:.2e}), duration/tau={duration / tau:.5f} (err {err_t:.2e})"


def case_en_050():
    return check_collision("collision_en050", 0.5)


def case_en_080():
    return check_collision("collision_en080", 0.8)


def case_en_095():
    return check_collision("collision_en095", 0.95)


def case_unequal_spheres():
    # radii 1 cm and 2 cm of the same glass: masses 1:8, so the reduced mass (not either mass)
    # sets tau; S12's lever arms differ but play no part in a head-on normal impact
    return check_collision("collision_unequal", 0.8, r1=0.01, r2=0.02)


def case_unequal_spheres_two_ranks():
    # the same collision on 2 ranks: the spheres sit on either side of the domain split
    e, duration, tau, _ = collide("collision_unequal_np2", 0.8, r1=0.01, r2=0.02, nprocs=2)
    pkdtest.assert_close(e, 0.8, 0.01, "restitution on 2 ranks")
    pkdtest.assert_close(duration, tau, 0.02, "contact duration on 2 ranks")
    return f"e={e:.5f}, duration/tau={duration / tau:.5f}"


def case_error_against_timestep():
    """The 'error against run time' report: restitution and duration errors against h/tau.
    Run time is proportional to tau/h (steps per contact)."""
    fractions = [10, 20, 50, 100, 200]    # steps per contact time
    notes = []
    for en in (0.5, 0.8):
        errors = []
        print(f"REPORT restitution error against h/tau (en = {en}, equal spheres)")
        print("REPORT   h/tau     e_measured   |e-en|/en   |T-tau|/tau")
        for n in fractions:
            e, duration, tau, _ = collide(f"collision_en{en:g}_h{n}", en, steps_per_tau=n)
            errors.append(abs(e - en) / en)
            print(f"REPORT   {1.0 / n:<8.4g}  {e:.7f}   {errors[-1]:.3e}   "
                  f"{abs(duration - tau) / tau:.3e}")
        # The error must fall as h shrinks. Asserted from tau/20 down, the range the plugin
        # accepts without a warning: above it (tau/10) the O(h) errors of opposite sign (the
        # damping lag of the integrator, the step at which the contact begins and ends) can
        # cancel by chance, so the coarsest point is reported but not ranked. Each step below
        # is a factor 2-2.5 in h, for which a first-order (or better) method lowers the error
        # by 2 or more: a strict decrease is a safe demand.
        ranked = list(zip(fractions, errors))[1:]
        for (n1, e1), (n2, e2) in zip(ranked, ranked[1:]):
            assert e2 < e1, (f"en={en}: restitution error did not fall from h=tau/{n1} "
                             f"({e1:.3e}) to h=tau/{n2} ({e2:.3e})")
        # and it converges to en: at tau/200 (4x finer than S12's advice) below 0.5%
        assert errors[-1] < 0.005, f"en={en}: error at h = tau/200 is {errors[-1]:.3e}"
        # at second order: S12's predicted velocities make the dashpot consistent to O(h^2),
        # so halving h (tau/100 -> tau/200) divides the error by ~4 (measured 4.0 for both
        # en); a first-order scheme (dashpot on the half-step velocity) gives ~2. Asking for
        # a factor 3 tells them apart with room for the O(h^3) remainder.
        assert errors[-1] < errors[-2] / 3.0, \
            f"en={en}: error fell only {errors[-2] / errors[-1]:.2f}x from tau/100 to tau/200"
        notes.append(f"en={en}: " + ", ".join(f"tau/{n} {err:.1e}"
                                               for n, err in zip(fractions, errors)))
    return "; ".join(notes)


def clamped_restitution(en):
    """The restitution of the linear spring-dashpot whose force is clamped at zero (F_N =
    max(0, kn x + Cn dx/dt)): the force vanishes at w_d t* = pi - 2 asin(zeta), before the
    overlap does, and the spheres part with their speed then: en exp(2 zeta asin(zeta) /
    sqrt(1 - zeta^2)) (docs/accuracy.md, the tensile section)."""
    zeta = pkdtest.damping_ratio(en)
    return en * math.exp(2.0 * zeta * math.asin(zeta) / math.sqrt(1.0 - zeta * zeta))


def case_limit_damping_as_stock_granular():
    """pair_coeff ssdem ... limit_damping against stock LAMMPS's pair granular hooke with
    damping coeff_restitution and its limit_damping: both clamp the same linear spring-dashpot
    at F_N = 0, whose restitution is then the clamped oscillator's, above en (0.5503 for en
    0.5, 0.8081 for 0.8). At h = tau/1000 ssdem gives it to 2e-6 (and en unclamped to 2e-6);
    the stock style, whose dashpot takes the half-step velocity and counts whole steps at the
    contact's ends, is first order: 7e-4 and 2e-4 off, as unclamped, so 2e-3 bounds it. The
    clamp's own effect, e(limit_damping) - e(without), is the same in both to 1e-4 (en 0.5)
    and 1.5% (en 0.8) of it: 5% bounds it. The keyword survives a restart file (the pair
    style's coefficients are written whole)."""
    notes = []
    for en in (0.5, 0.8):
        stock = ("pair_style granular\n"
                 f"pair_coeff * * hooke {KN!r} {en!r} damping coeff_restitution "
                 "tangential linear_nohistory 0.0 0.0{extra}\n")
        tag = f"{en:g}".replace(".", "")
        e_free, *_ = collide(f"limit_free_en{tag}", en, steps_per_tau=1000)
        e_ssdem, *_ = collide(f"limit_ssdem_en{tag}", en, steps_per_tau=1000,
                              pair=SSDEM_PAIR.format(kn=KN, en=en, extra="limit_damping"))
        e_stock_free, *_ = collide(f"limit_stock_free_en{tag}", en, steps_per_tau=1000,
                                   pair=stock.format(extra=""))
        e_stock, *_ = collide(f"limit_stock_en{tag}", en, steps_per_tau=1000,
                              pair=stock.format(extra=" limit_damping"))
        expected = clamped_restitution(en)
        assert expected > 1.01 * en, expected
        pkdtest.assert_close(e_free, en, 1e-4, f"ssdem without limit_damping, en {en}")
        pkdtest.assert_close(e_ssdem, expected, 1e-4, f"ssdem limit_damping, en {en}")
        pkdtest.assert_close(e_stock_free, en, 2e-3, f"granular without limit_damping, en {en}")
        pkdtest.assert_close(e_stock, e_ssdem, 2e-3, f"granular vs ssdem limit_damping, en {en}")
        pkdtest.assert_close(e_stock - e_stock_free, e_ssdem - e_free, 0.05,
                             f"the clamp's effect on the restitution, granular vs ssdem, en {en}")
        notes.append(f"en {en}: ssdem {e_ssdem:.5f}, granular {e_stock:.5f}, clamped "
                     f"oscillator {expected:.5f} (unclamped {e_free:.5f}, {e_stock_free:.5f})")
    # through a restart file, at S12's h = tau/50: the same rebound to round-off, the
    # clamped one and not the free one
    e_direct, *_ = collide("limit_direct", 0.5,
                           pair=SSDEM_PAIR.format(kn=KN, en=0.5, extra="limit_damping"))
    e_restart, *_ = collide("limit_restart", 0.5, restart=True,
                            pair=SSDEM_PAIR.format(kn=KN, en=0.5, extra="limit_damping"))
    assert abs(e_restart - e_direct) <= 1e-12 * e_direct, (e_restart, e_direct)
    assert e_direct > 0.54, e_direct
    notes.append(f"through a restart file {e_restart:.6f} = {e_direct:.6f}")
    return "; ".join(notes)


def case_restart_file_of_the_first_format():
    """Restart files written before limit_damping (format 1: the settings, then per type pair
    the seven coefficients, raw) still read: a format-2 file of the same deck is turned into
    format 1 (its mark and format number, and each pair's limit_damping flag, cut out), and
    the collision run from it gives the same rebound to the last bit."""
    import struct
    en, r = 0.5, 0.01
    m = mass(r)
    mu = m / 2
    tau = contact_time(en, mu)
    h = tau / 50
    gap = 0.1 * r
    values = dict(x1=-(r + gap / 2), x2=r + gap / 2, d1=2 * r, d2=2 * r, rho=DENSITY,
                  v1=V0 / 2, v2=-V0 / 2, kn=KN, en=en, skin=0.2 * r, h=h,
                  steps=int(math.ceil((gap / V0 + 2.0 * tau) / h)),
                  pair=SSDEM_PAIR.format(kn=KN, en=en, extra=""))
    setup = pkdtest.run(DECK_ATOMS.format(**values) + "write_restart spheres.restart\n",
                        "restart_format1_setup")
    data = (setup.workdir / "spheres.restart").read_bytes()
    mark = struct.pack("=di", -2026.1220, 2)
    assert data.count(mark) == 1, "the pair style's section has no format-2 mark"
    at = data.index(mark)
    # then overlap/warn, overlap/error (doubles), check (int); setflag (int), 7 doubles, flag
    settings = at + len(mark) + 8 + 8 + 4
    flag_at = settings + 4 + 7 * 8
    assert struct.unpack_from("=i", data, settings)[0] == 1
    assert struct.unpack_from("=i", data, flag_at)[0] == 0
    old = data[:at] + data[at + len(mark):flag_at] + data[flag_at + 4:]
    (setup.workdir / "format1.restart").write_bytes(old)
    results = {}
    for name in ("spheres", "format1"):
        deck = (f"read_restart {setup.workdir / (name + '.restart')}\ncomm_modify vel yes\n" +
                DECK_RUN.format(**values))
        res = pkdtest.run(deck, f"restart_format1_{name}")
        results[name] = (res["v1"], res["v2"])
    assert results["format1"] == results["spheres"], results
    e = (results["format1"][1] - results["format1"][0]) / V0
    pkdtest.assert_close(e, en, 0.01, "restitution after a format-1 restart")
    return f"format-1 file read: e = {e:.6f}, the same bits as from the format-2 file"


WALL = pkdtest.SPHERES_HEAD + """region box block -0.1 0.1 -0.1 0.1 0 0.2
create_box 1 box
create_atoms 1 single 0 0 {z0:.17g}
set atom 1 diameter {d:.17g} density {rho:.17g}
velocity all set 0 0 {vz:.17g}
pair_style ssdem check no
pair_coeff * * kn {kn:.17g} en 1.0
fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1 en {en:.17g}{extra}
fix 1 all nve/sphere
timestep {h:.17g}
run {steps}
print "PKD vz $(vz[1]:%.17g)"
"""


def case_limit_damping_on_a_wall():
    """A sphere onto a fix wall/pkd plane whose own en is 0.5 (the particle type's is 1): the
    wall's limit_damping keyword clamps its normal force, so the rebound is the clamped
    oscillator's 0.5503 of the impact speed (mu = m), and without it en, both to 1e-4 at
    h = tau/1000."""
    en, r, v0 = 0.5, 0.01, 0.2
    m = mass(r)
    tau = contact_time(en, m)
    h = tau / 1000
    gap = 0.1 * r
    steps = int(math.ceil((gap / v0 + 2.0 * tau) / h))
    out = {}
    for extra in ("", " limit_damping"):
        deck = WALL.format(z0=r + gap, d=2 * r, rho=DENSITY, vz=-v0, kn=KN, en=en, extra=extra,
                           h=h, steps=steps)
        out[extra] = pkdtest.run(deck, "collision_wall" + extra.replace(" ", "_"))["vz"] / v0
    pkdtest.assert_close(out[""], en, 1e-4, "wall without limit_damping")
    pkdtest.assert_close(out[" limit_damping"], clamped_restitution(en), 1e-4,
                         "wall with limit_damping")
    return f"rebound {out[''] :.5f} without, {out[' limit_damping']:.5f} with limit_damping"


RIGID = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -5 5 -3 3 -3 3
create_box 1 box
create_atoms 1 single -2.0 0 0
create_atoms 1 single -1.0 0 0
create_atoms 1 single 0.2 0 0
set group all diameter 1.0
set group all mass 1.0
group body id 1 2
group free id 3
pair_style ssdem
pair_coeff * * kn 1.0e4 en {en}
neigh_modify exclude group body body
fix rb body rigid single
fix move free nve/sphere
velocity body set 1.0 0 0
velocity free set 0 0 0
timestep {dt!r}
variable vb equal vcm(body,x)
variable vs equal vx[3]
run {steps}
print "PKD vb $(v_vb:%.17g)"
print "PKD vs $(v_vs:%.17g)"
"""


def case_rigid_body_collides_with_its_mass():
    """A rigid dumbbell (fix rigid: two spheres of mass 1, body mass 2) hits a free sphere of
    mass 1 head on. The contact's reduced mass is the body's, 2/3 (as in stock LAMMPS's
    granular styles), so the restitution is en to the second order of h (1e-4 at tau/100);
    with the atom's own mass (1/2) the dashpot would be sqrt(3/4) too weak and e = 0.551
    for en = 0.5: the 1% tolerance tells the two apart. Momentum is conserved to round-off."""
    en, mu, kn = 0.5, 2.0 / 3.0, 1.0e4
    tau = pkdtest.contact_time(kn, en, mu)
    r = pkdtest.run(RIGID.format(en=en, dt=tau / 100, steps=int(0.5 / (tau / 100))),
                    "collision_rigid")
    vb, vs = r["vb"], r["vs"]
    e = (vs - vb) / 1.0
    pkdtest.assert_close(e, en, 0.01, "restitution of a rigid body's contact")
    assert abs(2.0 * vb + vs - 2.0) < 1e-12, f"momentum {2 * vb + vs} vs 2"
    return f"e = {e:.5f} for en = {en}"


if __name__ == "__main__":
    pkdtest.main([case_en_050, case_en_080, case_en_095, case_unequal_spheres,
                  case_rigid_body_collides_with_its_mass, case_limit_damping_as_stock_granular,
                  case_limit_damping_on_a_wall, case_restart_file_of_the_first_format,
                  case_unequal_spheres_two_ranks, case_error_against_timestep])
