"""Friction of pair_style ssdem: static and sliding friction, twisting and rolling friction.

A mobile sphere (atom 2) rests on a fixed sphere (atom 1, in no integrating fix, so it never
moves; its velocity and spin stay zero) under a constant normal load F_N applied by fix addforce.
It starts at the static overlap x0 = F_N/kn with zero velocity, so the normal spring balances the
load from the first step and |F_N| = kn x0 throughout (there is no normal motion to damp).
"""

import math

import numpy as np

import pkdtest

DENSITY = 2500.0    # kg/m^3
R = 0.01            # m, the mobile sphere
KN = 1.0e4          # N/m
KT = 2.0 / 7.0 * KN
LOAD = 1.0          # N: static overlap LOAD/KN = 1e-4 m = 1% of R, below the 3% alarm


def mass(r):
    return DENSITY * 4.0 / 3.0 * math.pi * r**3


def contact_time(en, mu):
    return pkdtest.contact_time(KN, en, mu)


DECK = pkdtest.SPHERES_HEAD + """region box block {lo:.17g} {hi:.17g} {lo:.17g} {hi:.17g} {lo:.17g} {hi:.17g}
create_box 2 box
create_atoms 1 single 0 0 0
create_atoms 2 single 0 0 {z2:.17g}
set atom 1 diameter {d1:.17g} density {rho:.17g}
set atom 2 diameter {d2:.17g} density {rho:.17g}
velocity all set 0 0 0
set atom 2 omega {wx:.17g} 0 {wz:.17g}
group mobile id 2
pair_style ssdem
pair_coeff * * kn {kn:.17g} kt {kt:.17g} en 0.5 et 0.5 mus {mus:.17g} mur {mur:.17g} mut {mut:.17g}
neighbor {skin:.17g} bin
fix move mobile {integrator}
variable ft equal {ftexpr}
fix push mobile addforce v_ft 0 {fz:.17g}
timestep {h:.17g}
compute w all property/atom omegax omegaz
compute w2 mobile reduce sum c_w[1] c_w[2]
variable t equal step*dt
variable x equal x[2]
variable z equal z[2]
variable vx equal vx[2]
variable wx equal c_w2[1]
variable wz equal c_w2[2]
fix trace all print 1 "${{t}} ${{x}} ${{z}} ${{vx}} ${{wx}} ${{wz}}" file trace.txt screen no
thermo 0
run {steps}
print "PKD m2 $(mass[2]:%.17g)"
print "PKD m1 $(mass[1]:%.17g)"
"""


def press(name, r1, *, mus=0.0, mur=0.0, mut=0.0, ft=0.0, wx=0.0, wz=0.0, integrator,
          duration, ramp=0.0):
    """Presses sphere 2 (radius R) onto fixed sphere 1 (radius r1); returns the trace columns
    t, x, z, vx, wx, wz of sphere 2, and the masses, h and tau. The tangential push ft is
    applied at once, or raised linearly from 0 over the time ramp."""
    m1, m2 = mass(r1), mass(R)
    mu = m1 * m2 / (m1 + m2)
    en = 0.5
    tau = contact_time(en, mu)
    h = tau / 50.0
    x0 = LOAD / KN
    if ramp > 0.0:    # linear rise, then constant
        ftexpr = f"{ft:.17g}*(step*dt/{ramp:.17g})*(step*dt<{ramp:.17g})+{ft:.17g}*(step*dt>={ramp:.17g})"
    else:
        ftexpr = f"{ft:.17g}"
    half = 1.5 * (r1 + R)
    deck = DECK.format(lo=-half, hi=half, z2=r1 + R - x0, d1=2 * r1, d2=2 * R, rho=DENSITY,
                       wx=wx, wz=wz, kn=KN, kt=KT, mus=mus, mur=mur, mut=mut, skin=0.1 * R,
                       integrator=integrator, ftexpr=ftexpr, fz=-LOAD, h=h,
                       steps=int(math.ceil(duration / h)))
    res = pkdtest.run(deck, name)
    trace = np.loadtxt(res.workdir / "trace.txt", comments="#")
    return trace.T, res["m1"], res["m2"], h, tau


# --- (a) static and sliding friction ---------------------------------------------------------
# The fixed sphere is large (radius 10 m) so the surface under the 1 cm sphere is nearly flat:
# after sliding a distance d the normal has turned by d/(R1+R), which tips a fraction of the load
# into the tangent plane; over the millimetres of these runs that is ~1e-4 of F_N (see below).
# The mobile sphere is integrated by fix nve, translation only: its spin stays zero. With
# nve/sphere a sphere pushed at its centre rolls instead of standing still, whatever mu_s; holding
# the spin isolates the sliding friction this case is about.
R_BIG = 10.0
MUS = 0.5


def case_static_friction_holds():
    ft = 0.5 * MUS * LOAD                       # half the Coulomb limit
    (t, x, z, vx, _, _), _, m2, h, _ = press("friction_stick", R_BIG, mus=MUS, ft=ft,
                                             integrator="nve", duration=0.2)
    x_spring = ft / KT                          # static balance: kt S = F_t
    # The tangential spring-dashpot (kt, Ct from et) is a damped oscillator driven by a step
    # F_t: the displacement overshoots to (1 + et) F_t/kt = 1.5 F_t/kt at most (the overshoot
    # of a step response is the restitution e^(-pi zeta/sqrt(1-zeta^2)) = et). 1.6 leaves room
    # for the small damping-force terms; a sliding sphere would leave this bound within ms.
    assert np.max(np.abs(x)) <= 1.6 * x_spring, f"max displacement {np.max(np.abs(x))}"
    # It rests at kt S = F_t. The load's tilt (x/R1 ~ 1e-5 of F_N along the tangent) and the
    # spring's rotation with the normal change that by ~1e-5; 1e-3 is far above them and far
    # below what one slip would do (a slip resets S to the Coulomb limit, 2 F_t/kt).
    pkdtest.assert_close(x[-1], x_spring, 1e-3, "resting tangential displacement")
    # The velocity decays as exp(-zeta_t w_t t): zeta_t = 0.215, w_t = sqrt(kt/m) = 522/s, so
    # after 0.2 s from its initial scale F_t/sqrt(kt m) = 0.046 m/s to ~1e-11 m/s. 1e-6 m/s
    # (one millionth of a sliding speed after the same time, a t ~ 5 m/s) allows for noise.
    assert abs(vx[-1]) < 1e-6, f"final velocity {vx[-1]}"
    return f"rests at {x[-1] / x_spring:.6f} F_t/kt, |v| = {abs(vx[-1]):.1e} m/s"


def case_sliding_friction():
    ft = 1.5 * MUS * LOAD                       # 1.5 times the Coulomb limit
    (t, x, z, vx, _, _), _, m2, h, tau = press("friction_slide", R_BIG, mus=MUS, ft=ft,
                                               integrator="nve", duration=0.02)
    a_expected = (ft - MUS * LOAD) / m2
    # The spring reaches the Coulomb limit within a fraction of a tangential period (~12 ms
    # period; it slips once kt S + Ct u_t > mu_s F_N, a few ms); fit vx over the second half.
    window = t >= 0.5 * t[-1]
    a_measured = np.polyfit(t[window], vx[window], 1)[0]
    # Once slipping, |F_T| = mu_s |F_N| exactly (the kernel puts it on the limit) and F_N = kn x0
    # is constant, so the acceleration is constant: velocity Verlet integrates a constant force
    # exactly. What is left is geometry: after sliding d = 5 mm the normal has turned by
    # d/R1 = 5e-4 rad, tipping 5e-4 F_N = 5e-4 N of the load along the slope against a net
    # 0.25 N (0.2%), and changing F_N by ~1e-7. A 1% tolerance is 5x that.
    err = pkdtest.assert_close(a_measured, a_expected, 0.01, "sliding acceleration")
    # and it does slide: a stuck sphere moves by ~F_t/kt = 0.26 mm at most
    assert x[-1] > 10 * ft / KT, f"displacement {x[-1]} is not sliding"
    return f"a = {a_measured:.5g} m/s^2 vs {a_expected:.5g} (err {err:.1e})"


def case_threshold_quasistatic():
    """The push raised slowly to 0.95 and to 1.05 times mu_s |F_N|: the threshold itself."""
    ramp = 0.1    # s: 8 tangential periods (2 pi sqrt(m/kt) = 12 ms), so the spring follows
    # the push with a dynamic excess of ~F_t/(ramp w_t) = 2% of F_t, damped: the force stays
    # below 0.95*1.02 < 1 of the limit in the first run and passes it in the second
    out = []
    for frac, name in ((0.95, "friction_below"), (1.05, "friction_above")):
        ft = frac * MUS * LOAD
        (t, x, z, vx, _, _), _, m2, h, _ = press(name, R_BIG, mus=MUS, ft=ft, integrator="nve",
                                                 duration=2 * ramp, ramp=ramp)
        x_spring = ft / KT
        if frac < 1:
            # held: resting where kt S = F_t, to 1e-3 as in case_static_friction_holds (the
            # ramp's end leaves a 2% oscillation that decays as exp(-112/s * 0.1 s) = 1e-5)
            pkdtest.assert_close(x[-1], x_spring, 1e-3, "displacement held at 0.95 mu_s F_N")
            assert abs(vx[-1]) < 1e-4, f"still moving at 0.95 mu_s F_N: {vx[-1]}"
            out.append(f"0.95: rests at {x[-1] / x_spring:.5f} F_t/kt")
        else:
            # slides: the push passes the limit at t = ramp/1.05 and the net force grows from
            # there, so within the hold the sphere slides far beyond any spring stretch
            # (~x_spring = 0.18 mm) and keeps speeding up
            assert x[-1] > 10 * x_spring, f"not sliding at 1.05 mu_s F_N: x = {x[-1]}"
            assert vx[-1] > vx[len(vx) * 3 // 4] > 0, "not accelerating at 1.05 mu_s F_N"
            out.append(f"1.05: slid {x[-1] * 1e3:.2f} mm")
    return ", ".join(out)


# --- (b), (c) twisting and rolling friction -------------------------------------------------
# Two equal spheres (R1 = R). Spin alone moves no point of the contact along the tangent plane
# in (b) (spin about the normal) and, with mus = 0, no tangential force acts in (c): the only
# torque is the twisting or rolling couple, of constant size for a constant load, so the spin
# falls linearly at the analytic rate once the contact is older than tau, and not before.

def check_spin_decay(name, *, mus, mur, mut, wx, wz, rate_expected):
    (t, x, z, vx, wxs, wzs), m1, m2, h, tau = press(name, R, mus=mus, mur=mur, mut=mut, wx=wx,
                                                    wz=wz, integrator="nve/sphere",
                                                    duration=0.03)
    w = wxs if wx else wzs
    w0 = wx or wz
    mu = m1 * m2 / (m1 + m2)
    tau = contact_time(0.5, mu)                 # the kernel's threshold age, from LAMMPS' masses
    # Before the contact is one contact time old the spin is untouched, to the last bit.
    young = t < tau - 1.5 * h
    assert np.all(w[young] == w0), "rolling/twisting friction acted on a contact younger than tau"
    # Linear decay once active, until it stops: fit from 2 steps after tau to 90% of the stop.
    t_stop = tau + abs(w0) / rate_expected
    assert t[-1] > t_stop, "run too short"
    window = (t > tau + 2 * h) & (t < tau + 0.9 * (t_stop - tau))
    slope = np.polyfit(t[window], w[window], 1)[0]
    # The torque is constant (|F_N| = kn x0 holds exactly: no normal motion) and velocity
    # Verlet integrates a constant torque exactly, so the slope is exact up to round-off in the
    # fit (~1e-12) and in x0 (2R - z2, ~1e-13 relative). 1e-6 allows for both with margin.
    err = pkdtest.assert_close(-slope * math.copysign(1.0, w0), rate_expected, 1e-6,
                               f"{name}: spin deceleration")
    # After it stops the couple only chatters about zero, one step's change at most, and never
    # reverses the spin: |omega| <= rate*h (plus round-off).
    tail = t > t_stop + 2 * h
    assert np.all(np.abs(w[tail]) <= rate_expected * h * (1 + 1e-9)), \
        f"{name}: spin after stopping up to {np.max(np.abs(w[tail]))}"
    # and the sphere stayed in place: these couples exert no force
    assert np.all(vx == 0.0), f"{name}: the sphere moved (max |vx| {np.max(np.abs(vx))})"
    return f"d(omega)/dt = {-slope * math.copysign(1.0, w0):.7g} vs {rate_expected:.7g} " \
           f"(err {err:.1e})"


def inertia():
    return 0.4 * mass(R) * R**2                 # fix nve/sphere's I for a solid sphere


def case_twisting_friction():
    mut = 0.5
    x0 = LOAD / KN
    r = 2 * R - x0
    lp = 0.5 * r                                # equal spheres: the contact circle is midway
    rc = math.sqrt(R**2 - lp**2)                # its radius, ~ sqrt(R x0) = 1 mm
    rate = mut * LOAD * rc / inertia()
    # mus > 0 too, with the friction spring in play: spin about the normal gives no u_t
    return check_spin_decay("friction_twist", mus=0.3, mur=0.0, mut=mut, wx=0.0, wz=-20.0,
                            rate_expected=rate)


def case_rolling_friction():
    mur = 0.2
    r_reduced = R * R / (R + R)
    rate = mur * LOAD * r_reduced / inertia()
    # mus = 0: no tangential force, so the spin about x (perpendicular to the normal z) feels
    # only the rolling couple
    return check_spin_decay("friction_roll", mus=0.0, mur=mur, mut=0.0, wx=15.0, wz=0.0,
                            rate_expected=rate)


def case_rolling_and_twisting_together():
    # both at once, spin tilted: each part of the spin decays at its own rate
    mur, mut = 0.2, 0.5
    (t, x, z, vx, wxs, wzs), m1, m2, h, _ = press("friction_roll_twist", R, mus=0.0, mur=mur,
                                                  mut=mut, wx=15.0, wz=-20.0,
                                                  integrator="nve/sphere", duration=0.01)
    mu = m1 * m2 / (m1 + m2)
    tau = contact_time(0.5, mu)
    x0 = LOAD / KN
    rc = math.sqrt(R**2 - (R - 0.5 * x0) ** 2)
    rates = {"rolling": mur * LOAD * 0.5 * R / inertia(), "twisting": mut * LOAD * rc / inertia()}
    # fit while both still turn: until 90% of the earlier stop (rolling: 15/2387 s after tau)
    t_stop = tau + min(15.0 / rates["rolling"], 20.0 / rates["twisting"])
    window = (t > tau + 2 * h) & (t < tau + 0.9 * (t_stop - tau))
    for w, rate, what in ((wxs, rates["rolling"], "rolling"), (wzs, rates["twisting"], "twisting")):
        slope = np.polyfit(t[window], w[window], 1)[0]
        # exact as above (constant couples): 1e-6
        pkdtest.assert_close(abs(slope), rate, 1e-6, f"{what} deceleration with both on")
        assert slope * w[0] < 0, f"{what} couple does not oppose the spin"
    return None


if __name__ == "__main__":
    pkdtest.main([case_static_friction_holds, case_sliding_friction, case_threshold_quasistatic,
                  case_twisting_friction,
                  case_rolling_friction, case_rolling_and_twisting_together])
