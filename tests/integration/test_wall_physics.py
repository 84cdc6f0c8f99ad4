"""Physics of fix wall/pkd: incline rolling and sliding, restitution on every wall's face,
contact normals at edges, rims and corners, moving walls (an oscillating plate, a tumbler) with
momentum accounting, and the extreme cases (a centre on a wall, on an axis, at a shell's centre,
and overlaps beyond pair ssdem's overlap/error). Issue 3, tests 1, 2, 3 and 5.

A wall is a body of infinite mass and radius (core/ssdem_contact.h, ssdem_wall_contact): the
reduced mass of a contact is the particle's mass m, so its contact time is
tau = contact_time(kn, en, m); the lever arm to the contact point is l = R - x (x the overlap),
and rolling friction's arm is R.
"""

import math

import numpy as np

import pkdtest

DENSITY = 2500.0    # kg/m^3
R = 0.01            # m
KN = 1.0e4          # N/m
G = 9.81            # m/s^2
EPS = np.finfo(float).eps


def mass(r=R):
    return DENSITY * 4.0 / 3.0 * math.pi * r**3     # as "set density" for a 3d sphere


def tau_wall(en, m=None, kn=KN):
    return pkdtest.contact_time(kn, en, mass() if m is None else m)


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def vec(v):
    return " ".join(f"{c:.17g}" for c in v)


HEAD = pkdtest.SPHERES_HEAD + """region box block -{b} {b} -{b} {b} -{b} {b}
create_box 1 box
"""

# --- one sphere against one wall, traced every step -----------------------------------------
ONE = HEAD + """create_atoms 1 single {pos}
set atom 1 diameter {d:.17g} density {rho:.17g}
velocity all set {vel}
set atom 1 omega {omega}
pair_style ssdem {pair_opts}
pair_coeff * * kn {kn:.17g} kt {kt:.17g} en {en:.17g} et {et:.17g} mus {mus:.17g} mur {mur:.17g} mut 0
neighbor {skin:.17g} bin
fix w all wall/pkd {wall}
{gravity}
fix 1 all nve/sphere
timestep {h:.17g}
compute w all property/atom omegax omegay omegaz
compute ws all reduce sum c_w[1] c_w[2] c_w[3]
variable t equal step*dt
fix trace all print {every} "${{t}} $(x[1]:%.17g) $(y[1]:%.17g) $(z[1]:%.17g) $(vx[1]:%.17g) $(vy[1]:%.17g) $(vz[1]:%.17g) $(c_ws[1]:%.17g) $(c_ws[2]:%.17g) $(c_ws[3]:%.17g) $(f_w[1]:%.17g) $(f_w[2]:%.17g) $(f_w[3]:%.17g) $(f_w[7]:%.17g)" file trace.txt screen no
thermo 0
run {steps}
print "PKD m $(mass[1]:%.17g)"
"""


def one_sphere(name, wall, pos, vel=(0, 0, 0), omega=(0, 0, 0), *, en=0.5, et=0.5, mus=0.0,
               mur=0.0, gravity=None, duration, h=None, every=1, box=0.2, pair_opts="",
               pair_en=None):
    """Runs one sphere of radius R against `wall` (the words after wall/pkd); returns a dict of
    the trace columns (t, x, v, w: n x 3, fw: the fix's force, nc: its contact count), m, h,
    tau. pair_en: the particle type's own en when the wall sets its own (default: en)."""
    m = mass()
    tau = tau_wall(en, m)
    h = tau / 50.0 if h is None else h
    grav = "" if gravity is None else f"fix g all gravity {G:.17g} vector {vec(gravity)}"
    deck = ONE.format(b=box, pos=vec(pos), d=2 * R, rho=DENSITY, vel=vec(vel), omega=vec(omega),
                      pair_opts=pair_opts, kn=KN, kt=2.0 / 7.0 * KN,
                      en=en if pair_en is None else pair_en, et=et, mus=mus, mur=mur,
                      skin=0.1 * R, wall=wall, gravity=grav, h=h, every=every,
                      steps=int(math.ceil(duration / h)))
    res = pkdtest.run(deck, name)
    a = np.loadtxt(res.workdir / "trace.txt", comments="#")
    m = res["m"]
    return {"t": a[:, 0], "x": a[:, 1:4], "v": a[:, 4:7], "w": a[:, 7:10], "fw": a[:, 10:13],
            "nc": a[:, 13], "m": m, "h": h, "tau": tau_wall(en, m)}


# =============================================================================================
# 1. Incline
# =============================================================================================
# The sphere starts at rest at its static overlap x0 = m g cos(theta)/kn along the normal
# (1e-3 R), so the normal spring balances the load from the first step and the overlap stays at
# x0 (the motion is parallel to the wall). Friction acts at the contact point, at l = R - x0 from
# the centre, so rolling without slipping obeys m a = m g sin - F, I a/l = l F with I = 2/5 m R^2:
#     a = g sin / (1 + I/(m l^2)),
# which is (5/7) g sin to (2/7)(2 x0/R) = 6e-4: the test checks the exact value tightly and the
# textbook one to 1e-3.
MUS = 0.5


def lever(theta, m):
    return R - m * G * math.cos(theta) / KN


def rolling_acceleration(theta, m, mur=0.0):
    """With rolling friction mu_r F_N R opposing the spin: I a/l = l F - mur N R, so
    a = g (sin - mur cos R/l) / (1 + I/(m l^2))."""
    l = lever(theta, m)
    return G * (math.sin(theta) - mur * math.cos(theta) * R / l) / (1.0 + 0.4 * R**2 / l**2)


def fit_acceleration(t, v, t0, t1):
    sel = (t >= t0) & (t <= t1)
    return np.polyfit(t[sel], v[sel], 1)[0]


def case_incline_rolls_without_slipping():
    """Tilted plane (orient (-sin, 0, cos)), vertical gravity, tan(theta) = 0.36 < 7/2 mu_s."""
    theta = math.radians(20.0)
    n = np.array([-math.sin(theta), 0.0, math.cos(theta)])
    down = np.array([-math.cos(theta), 0.0, -math.sin(theta)])    # downhill, in the plane
    m = mass()
    x0 = m * G * math.cos(theta) / KN
    tr = one_sphere("wall_incline_roll", f"plane origin 0 0 0 orient {vec(n)}", (R - x0) * n,
                    mus=MUS, gravity=(0, 0, -1), duration=0.15, every=5)
    t, v, w = tr["t"], tr["v"], tr["w"]
    s_dot = v @ down
    # The tangential spring starts empty and the static friction force builds up within a
    # tangential period (2 pi sqrt(2/7 m / kt) = 6 ms) and rings down at ~400/s (et = 0.5):
    # after 30 ms the ringing is below 1e-5 of the signal. Fit from there.
    a = fit_acceleration(t, s_dot, 0.03, t[-1])
    a_exact = rolling_acceleration(theta, m)
    # The force is then constant (static friction (2/7) m g sin, below mu_s m g cos) and
    # velocity Verlet integrates a constant force exactly; what is left is the residual ringing
    # (< 1e-5) and the fit's round-off: 1e-4.
    err = pkdtest.assert_close(a, a_exact, 1e-4, "rolling acceleration (lever R - x0)")
    # the textbook value: differs from the exact one by (2/7) 2 x0/R = 6e-4 (see above)
    pkdtest.assert_close(a, 5.0 / 7.0 * G * math.sin(theta), 1e-3, "rolling acceleration 5/7 g sin")
    # Without slipping: the contact point's velocity v + w x (-l n) stays at the spring's
    # scale. A slip at the sliding rate g (sin - 7/2 mu_s cos) < 0 is excluded; compare
    # with the centre's speed at the end (~0.5 m/s): below 1e-4 of it after the ringing.
    l = lever(theta, m)
    slip = v + np.cross(w, -l * n)
    late = t >= 0.03
    assert np.max(np.linalg.norm(slip[late], axis=1)) < 1e-4 * abs(s_dot[-1]), \
        f"slips: {np.max(np.linalg.norm(slip[late], axis=1))} m/s"
    # and stays on the plane: the normal distance is R - x0 to round-off of the positions
    dist = tr["x"] @ n
    assert np.max(np.abs(dist - (R - x0))) < 1e-3 * x0, "left the static overlap"
    return f"a = {a:.7g} vs {a_exact:.7g} (err {err:.1e}); 5/7 g sin = {5 / 7 * G * math.sin(theta):.7g}"


def case_incline_slides():
    """Horizontal plane, gravity tilted by theta, tan(theta) = 0.577 > 7/2 mu_s = 0.35."""
    theta = math.radians(30.0)
    mus = 0.1
    m = mass()
    x0 = m * G * math.cos(theta) / KN
    tr = one_sphere("wall_incline_slide", "plane origin 0 0 0 orient 0 0 1", (0, 0, R - x0),
                    mus=mus, gravity=(math.sin(theta), 0, -math.cos(theta)), duration=0.1,
                    every=5)
    t, v, w = tr["t"], tr["v"], tr["w"]
    a = fit_acceleration(t, v[:, 0], 0.02, t[-1])
    a_expected = G * (math.sin(theta) - mus * math.cos(theta))
    # Once slipping (within the spring's first few ms) |F_T| = mu_s |F_N| exactly with
    # F_N = kn x0 constant: a constant force, integrated exactly. 1e-6 leaves room for
    # the fit's round-off and the ringing of the normal spring (none: it starts balanced).
    err = pkdtest.assert_close(a, a_expected, 1e-6, "sliding acceleration")
    # It slides: the contact point speeds up at g (sin - 7/2 mu_s cos) = 1.93 m/s^2
    l = lever(theta, m)
    slip = v[:, 0] + np.cross(w, [0, 0, -l])[:, 0]
    slip_rate = fit_acceleration(t, slip, 0.02, t[-1])
    # friction's torque arm is l: the spin grows at l mu_s N / I, and the contact point's slip
    # speeds up at g (sin - mu_s cos (1 + 5/2 l^2/R^2)); constant forces: 1e-6 as above
    slip_expected = G * (math.sin(theta) - mus * math.cos(theta) * (1 + 2.5 * l**2 / R**2))
    pkdtest.assert_close(slip_rate, slip_expected, 1e-6, "slip acceleration")
    return f"a = {a:.8g} vs {a_expected:.8g} (err {err:.1e})"


def case_rolling_friction_decelerates():
    """Flat plane, no tilt: a sphere rolling at v0 decelerates at (5/7) mu_r g R/l once the
    contact is older than tau (and rolls at v0 until then)."""
    mur = 0.05
    m = mass()
    x0 = m * G / KN
    l = R - x0
    v0 = 0.3
    tr = one_sphere("wall_rolling_friction_flat", "plane origin 0 0 0 orient 0 0 1",
                    (0, 0, R - x0), vel=(v0, 0, 0), omega=(0, v0 / l, 0), mus=MUS, mur=mur,
                    gravity=(0, 0, -1), duration=0.1)
    t, v, w, h, tau = tr["t"], tr["v"], tr["w"], tr["h"], tr["tau"]
    # before tau: no rolling friction; the sphere starts rolling exactly (v0 = w l), so no
    # tangential force either: the velocity stays v0, to 1e-12 (the kernel's lever R - (R - z)
    # differs from l by an ulp: a slip of ~1e-18 m/s; the couple would change v by 2e-5 a step)
    young = t < tau - 1.5 * h
    assert np.all(np.abs(v[young, 0] - v0) < 1e-12), \
        "rolling friction acted before the contact was tau old"
    a_expected = -rolling_acceleration(0.0, m, mur)    # a deceleration: positive here
    # The couple switches on at tau: the tangential spring answers within a tangential period
    # and rings down at ~400/s (et = 0.5); fit from tau + 30 ms (ringing < 1e-5) to before the
    # stop (v0/a = 0.087 s after tau).
    t_stop = tau + v0 / a_expected
    assert t[-1] > tau + 0.045, "run too short"
    a = -fit_acceleration(t, v[:, 0], tau + 0.03, min(t[-1], tau + 0.9 * (t_stop - tau)))
    # constant couple mu_r (kn x0) R and constant static friction: exact but for the ringing,
    # 1e-4 as for the incline
    err = pkdtest.assert_close(a, a_expected, 1e-4, "rolling-friction deceleration")
    pkdtest.assert_close(a, 5.0 / 7.0 * mur * G, 1e-3, "deceleration 5/7 mu_r g (R/l ~ 1)")
    return f"deceleration {a:.7g} vs {a_expected:.7g} (err {err:.1e})"


def case_rolling_friction_on_incline():
    """Tilted gravity, tan(theta) = 0.36, mu_r = 0.1: rolls down at (5/7) g (sin - mu_r cos R/l)
    once the couple acts."""
    theta = math.radians(20.0)
    mur = 0.1
    m = mass()
    x0 = m * G * math.cos(theta) / KN
    tr = one_sphere("wall_rolling_friction_incline", "plane origin 0 0 0 orient 0 0 1",
                    (0, 0, R - x0), mus=MUS, mur=mur,
                    gravity=(math.sin(theta), 0, -math.cos(theta)), duration=0.15, every=5)
    t, v = tr["t"], tr["v"]
    a = fit_acceleration(t, v[:, 0], tr["tau"] + 0.03, t[-1])
    a_expected = rolling_acceleration(theta, m, mur)
    # as in case_rolling_friction_decelerates: 1e-4. The rolling couple removes
    # mur cos/sin = 26% of the free-rolling acceleration: a missing or doubled couple fails by
    # far, and an arm l = R - x0 instead of R (2e-3 of the couple) shifts a by 7e-4.
    err = pkdtest.assert_close(a, a_expected, 1e-4, "rolling acceleration with mu_r")
    # and it is really slowed: free rolling would be 37% faster
    assert a < 0.8 * rolling_acceleration(theta, m), "rolling friction has no effect"
    return f"a = {a:.7g} vs {a_expected:.7g} (err {err:.1e})"


# =============================================================================================
# 2. Restitution on every face; normals at edges, rims and corners
# =============================================================================================
V0 = 0.2     # m/s: peak overlap v0 sqrt(m/kn) = 2e-4 m = 2% of R, below the 3% alarm
GAP = 0.1 * R


def bounce(name, wall, point, u, en=0.5, pair_en=None, et=0.5):
    """A sphere aimed head-on at `point` of the wall along the unit vector -u (u: the analytic
    normal, from the point to the centre): it starts at point + (R + GAP) u with velocity
    -V0 u. Returns (restitution along u, direction error of the rebound from u)."""
    u = unit(u)
    point = np.asarray(point, dtype=float)
    tau = tau_wall(en)
    duration = GAP / V0 + 3.0 * tau
    tr = one_sphere(name, wall, point + (R + GAP) * u, vel=-V0 * u, en=en, duration=duration,
                    pair_en=pair_en, et=et, every=10)
    nc = tr["nc"]
    assert nc.max() == 1, f"{name}: never touched or touched twice"
    assert nc[-1] == 0, f"{name}: still in contact at the end"
    vf = tr["v"][-1]
    e = float(vf @ u) / V0
    direction_error = float(np.linalg.norm(unit(vf) - u))
    return e, direction_error


# h = tau/50: the pair style's collision tests measure the restitution error there at 1.6e-3
# for en = 0.5 (test_collision.py), the strongest damping; the wall contact is the same law with
# mu = m. 1% is the requirement.
FACES = {
    "plane": ("plane origin 0 0 0 orient 0 0 1", (0.01, -0.02, 0), (0, 0, 1)),
    "plane_tilted": ("plane origin 0.01 0 0 orient 1 2 2", (0.01, 0, 0), (1, 2, 2)),
    "disk": ("disk origin 0 0 0 orient 0 0 1 radius 0.05", (0.02, 0.01, 0), (0, 0, 1)),
    "disk_underside": ("disk origin 0 0 0 orient 0 0 1 radius 0.05 hole-radius 0.01",
                       (0.02, 0.01, 0), (0, 0, -1)),
    "rectangle": ("rectangle origin -0.05 -0.04 0 vertex1 0.1 0 0 vertex2 0 0.08 0",
                  (0.01, 0.02, 0), (0, 0, 1)),
    "triangle": ("triangle origin -0.05 -0.05 0 vertex1 0.1 0 0 vertex2 0 0.1 0",
                 (-0.02, -0.02, 0), (0, 0, 1)),
    # from inside: the centre moves radially out to the wall, normal pointing to the axis
    "cylinder_infinite_inside": ("cylinder-infinite origin 0 0 0 orient 0 0 1 radius 0.05",
                                 (0.05, 0, 0.03), (-1, 0, 0)),
    "cylinder_finite_inside": ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.05 length 0.1",
                               (0, 0.05, 0.01), (0, -1, 0)),
    "shell_inside": ("shell origin 0 0 0 orient 0 0 1 radius 0.05 open-angle 90",
                     (0, 0, -0.05), (0, 0, 1)),
    "shell_inside_side": ("shell origin 0 0 0 orient 0 0 1 radius 0.05 open-angle 90",
                          0.05 * unit((1, 1, -1)), -unit((1, 1, -1))),
}


def case_restitution_on_faces():
    notes = []
    for en in (0.5, 0.8):
        for key, (wall, point, u) in FACES.items():
            e, derr = bounce(f"wall_face_{key}_en{en:g}", wall, point, u, en)
            # restitution: 1%, the requirement (measured 1e-3; see above)
            pkdtest.assert_close(e, en, 0.01, f"{key}: restitution en={en}")
            # a head-on impact on a face: the force is along the face normal u all the time,
            # so the rebound is along u to round-off (1e-16 per step); 1e-9 as required
            assert derr < 1e-9, f"{key}: rebound off the normal by {derr:.2e}"
            if en == 0.5:
                notes.append(f"{key} {e / en - 1:+.1e}")
    return "en=0.5: " + ", ".join(notes)


def case_restitution_wall_material():
    """The wall's own en (0.5) against particles whose own en = et = 1 (no damping in the pair
    style at all), against the same impact where en = 0.5 comes from the particle's type."""
    e_own, _ = bounce("wall_face_own_en", "plane origin 0 0 0 orient 0 0 1 en 0.5", (0, 0, 0),
                      (0, 0, 1), en=0.5, pair_en=1.0, et=1.0)
    e_type, _ = bounce("wall_face_type_en", "plane origin 0 0 0 orient 0 0 1", (0, 0, 0),
                       (0, 0, 1), en=0.5, et=1.0)
    # the requirement: 1%
    err = pkdtest.assert_close(e_own, 0.5, 0.01, "restitution with the wall's own en")
    # and the same contact law with the same kn, en, mass and h: the same numbers. A wall's
    # material is documented as overriding the particle's value, not as a different
    # integration; the two runs differ only in where en comes from, so they must agree to
    # round-off (1e-12; identical arithmetic gives 0).
    assert abs(e_own - e_type) <= 1e-12, (
        f"the wall's own en = 0.5 gives e = {e_own!r}, the particle type's en = 0.5 gives "
        f"{e_type!r}: the wall's damping is integrated differently when pair ssdem itself has "
        f"no damping (no predicted velocities)")
    return f"e = {e_own:.5f} (err {err:.1e})"


def s2(a):
    return math.sqrt(0.5) * a


# Edges, rims and corners: the sphere is aimed along the analytic normal u at the feature's
# point, from a side where that point is the wall's nearest: the nearest point stays the same
# point during the contact, so the force stays along u, the rebound goes back along u
# (to round-off) and its speed is en V0 (the same 1-D contact as on a face).
FEATURES = {
    # rectangle spanning [0,0.1] x [0,0.08] at z = 0
    "rectangle_edge": ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0",
                       (0.03, 0, 0), (0, -1, 0.7)),
    "rectangle_far_edge": ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0",
                           (0.1, 0.05, 0), (0.5, 0, -1)),
    "rectangle_corner": ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0",
                         (0, 0, 0), (-1, -2, 1.5)),
    "rectangle_far_corner": ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0",
                             (0.1, 0.08, 0), (1, 0.3, 0.2)),
    # a rotated rectangle: edges (0.06, 0.08, 0) and (-0.08, 0.06, 0), corner origin + vertex1
    "rectangle_rotated_corner": ("rectangle origin 0.01 0 0 vertex1 0.06 0.08 0 "
                                 "vertex2 -0.08 0.06 0", (0.07, 0.08, 0), (1.0, 0.5, 0.5)),
    "triangle_corner": ("triangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.1 0",
                        (0.1, 0, 0), (1, -0.5, 0.4)),
    "triangle_hypotenuse": ("triangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.1 0",
                            (0.04, 0.06, 0), (1, 1, -0.8)),
    # disk of radius 0.05 at z = 0: outer rim from outside and above, hole rim from the hole
    "disk_rim": ("disk origin 0 0 0 orient 0 0 1 radius 0.05",
                 (0.05 * 0.6, 0.05 * 0.8, 0), (0.6, 0.8, 1.0)),
    "disk_rim_edge_on": ("disk origin 0 0 0 orient 0 0 1 radius 0.05",
                         (0.05, 0, 0), (1, 0, 0)),
    "disk_hole_rim": ("disk origin 0 0 0 orient 0 0 1 radius 0.05 hole-radius 0.03",
                      (0, 0.03, 0), (0, -1, -1.2)),
    # cylinder-finite: rim at z = +-0.05, radius 0.04 (taper 0) or 0.04 (1 -+ 0.25)
    "cylinder_finite_rim": ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 length 0.1",
                            (0.04, 0, 0.05), (-0.6, 0, 0.8)),
    "cylinder_finite_rim_outside": ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 "
                                    "length 0.1", (0, -0.04, -0.05), (0, -1, -1)),
    "cylinder_tapered_rim": ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 length 0.1 "
                             "taper 0.25", (0.03, 0, 0.05), (0.3, 0, 1)),
    # a tapered cylinder's face from inside: the normal is tilted by atan(2 taper R / L)
    "cylinder_tapered_face": ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 length 0.1 "
                              "taper 0.25", (0.04, 0, 0), (-0.1, 0, -0.02)),
    # shell of radius 0.05 with a 90 degree opening about +z: rim at 45 degrees from +z
    "shell_rim": ("shell origin 0 0 0 orient 0 0 1 radius 0.05 open-angle 90",
                  (0.05 * s2(1), 0, 0.05 * s2(1)), (0, 0, 1)),
    "shell_rim_outside": ("shell origin 0 0 0 orient 0 0 1 radius 0.05 open-angle 90",
                          (0, 0.05 * s2(1), 0.05 * s2(1)), (0, 0.2, 1)),
}


def case_edges_rims_corners_rebound():
    notes = []
    en = 0.5
    for key, (wall, point, u) in FEATURES.items():
        e, derr = bounce(f"wall_feature_{key}", wall, point, u, en)
        # the rebound direction: 1e-9, the requirement (round-off gives ~1e-15); a face normal
        # used instead of the feature's would be off by O(1)
        assert derr < 1e-9, f"{key}: rebound off the analytic normal by {derr:.2e}"
        # and the impact is a normal one of restitution en: 1% as on faces
        pkdtest.assert_close(e, en, 0.01, f"{key}: restitution")
        notes.append(f"{key} {derr:.0e}")
    return ", ".join(notes)


# The same features at one step (run 0), from positions off the approach lines above: each atom
# has its own wall (a fix on its own group), at an overlap of 0.3 R. The force on the atom must
# be kn x along the analytic normal from the feature point to the centre; the fix's vector
# holds minus that force (it is the force on the wall), and the torque about the wall's origin.
STATIC = [
    # (wall, analytic nearest point, direction from it to the centre, in the feature's region)
    # (an edge's direction is normal to the edge: a component along it moves the nearest point)
    ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0", (0.07, 0.08, 0), (0, 1, -0.4)),
    ("rectangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.08 0", (0, 0, 0), (-1, -0.2, -0.5)),
    ("rectangle origin 0.01 0 0 vertex1 0.06 0.08 0 vertex2 -0.08 0.06 0", (0.01, 0, 0),
     (0.2, -1.4, 0.5)),
    ("triangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.1 0", (0, 0.1, 0), (-0.3, 1, 0.6)),
    ("triangle origin 0 0 0 vertex1 0.1 0 0 vertex2 0 0.1 0", (0.05, 0.05, 0), (1, 1, 0.3)),
    ("disk origin 0 0 0 orient 0 0 1 radius 0.05", (0.05 * 0.28, -0.05 * 0.96, 0),
     (0.28, -0.96, -0.5)),
    ("disk origin 0 0 0 orient 0 0 1 radius 0.05 hole-radius 0.02", (0.02, 0, 0), (-1, 0, 0.9)),
    ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 length 0.1", (0, 0.04, -0.05),
     (0, -0.5, -1)),
    ("cylinder-finite origin 0 0 0 orient 0 0 1 radius 0.04 length 0.1 taper -0.25",
     (-0.05, 0, 0.05), (-1, 0, 0.3)),
    ("shell origin 0 0 0 orient 0 0 1 radius 0.05 open-angle 120",
     (0.05 * math.sin(math.radians(60)), 0, 0.05 * math.cos(math.radians(60))), (0.2, 0, 1)),
]


def static_forces(name, walls, centres, radius=R, pair_opts=""):
    """One atom per (wall, centre), each with its own fix; run 0. Returns (forces on the atoms,
    torques on the atoms, the fixes' vectors (n x 7), m)."""
    lines = []
    spread = 1.0
    for k, c in enumerate(centres):
        # each atom and its wall shifted far from the others along x (the pair style sees
        # no contacts); shifting the wall keeps the geometry
        lines.append(f"create_atoms 1 single {vec(np.asarray(c) + (k * spread, 0, 0))}")
    for k in range(len(centres)):
        lines.append(f"group a{k} id {k + 1}")
    for k, wall in enumerate(walls):
        words = wall.split()
        i = words.index("origin")
        o = np.array([float(w) for w in words[i + 1:i + 4]]) + (k * spread, 0, 0)
        words[i + 1:i + 4] = [f"{c:.17g}" for c in o]
        lines.append(f"fix w{k} a{k} wall/pkd {' '.join(words)}")
    n = len(centres)
    prints = []
    for k in range(n):
        # printed by fix print at the run's setup (step 0), where the computes are current
        lines3 = (f"PKD f{k} $(fx[{k + 1}]:%.17g) $(fy[{k + 1}]:%.17g) $(fz[{k + 1}]:%.17g)",
                  f"PKD t{k} $(c_tq{k}[1]:%.17g) $(c_tq{k}[2]:%.17g) $(c_tq{k}[3]:%.17g)",
                  f"PKD v{k} " + " ".join(f"$(f_w{k}[{j}]:%.17g)" for j in range(1, 8)))
        prints.append(f"compute tq{k} a{k} reduce sum c_tq[1] c_tq[2] c_tq[3]")
        for j, text in enumerate(lines3):
            prints.append(f'fix out{k}_{j} all print 1 "{text}"')
    deck = pkdtest.SPHERES_HEAD + f"""region box block -1 {n * spread + 1} -1 1 -1 1
create_box 1 box
{chr(10).join(lines[:n])}
set group all diameter {2 * radius:.17g} density {DENSITY:.17g}
velocity all set 0 0 0
pair_style ssdem {pair_opts}
pair_coeff * * kn {KN:.17g} en 0.5 mus 0.5 mur 0.1
neighbor {0.1 * radius:.17g} bin
{chr(10).join(lines[n:])}
fix 1 all nve/sphere
compute tq all property/atom tqx tqy tqz
{chr(10).join(prints)}
thermo 0
run 0
"""
    res = pkdtest.run(deck, name)
    # the "PKD name value" parser takes one value a line: read the lines here
    rows = {}
    for line in res.output.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] == "PKD":
            rows[parts[1]] = np.array([float(p) for p in parts[2:]])
    if "f0" not in rows:
        raise AssertionError(f"no forces printed:\n{res.output[-3000:]}")
    f = np.array([rows[f"f{k}"] for k in range(n)])
    tq = np.array([rows[f"t{k}"] for k in range(n)])
    vecs = np.array([rows[f"v{k}"] for k in range(n)])
    return f, tq, vecs, res


def case_edges_rims_corners_force_at_one_step():
    walls = [w for w, _, _ in STATIC]
    points = [np.array(p, dtype=float) for _, p, _ in STATIC]
    dirs = [unit(d) for _, _, d in STATIC]
    depth = 0.7 * R                  # centre-to-point distance: overlap 0.3 R
    centres = [p + depth * d for p, d in zip(points, dirs)]
    f, tq, vecs, _ = static_forces("wall_static_features", walls, centres)
    worst = 0.0
    for k, (p, d, c) in enumerate(zip(points, dirs, centres)):
        mag = np.linalg.norm(f[k])
        # direction within 1e-9 (the requirement; the normal is computed from positions of
        # ~0.1 m to ~1e-17 m, so round-off is ~1e-15)
        err = np.linalg.norm(f[k] / mag - d)
        worst = max(worst, err)
        assert err < 1e-9, f"{walls[k]}: force off the analytic normal by {err:.2e} ({f[k]})"
        # magnitude kn x (at rest: no dashpot; fresh contact: no friction): to round-off
        pkdtest.assert_close(mag, KN * (R - depth), 1e-12, f"{walls[k]}: |F| = kn x")
        # the fix's vector: the force on the wall is minus the force on the atom (bit for bit:
        # one contact), one contact, and the torque about the wall's origin (shifted with it)
        # is (point - origin) x (-F); at rest there is no couple
        assert np.all(vecs[k][:3] == -f[k]), f"{walls[k]}: f_ID[1..3] {vecs[k][:3]} != -F"
        assert vecs[k][6] == 1.0, f"{walls[k]}: {vecs[k][6]} contacts"
        words = walls[k].split()
        i = words.index("origin")
        origin = np.array([float(w) for w in words[i + 1:i + 4]])
        expected_torque = np.cross(p - origin, -f[k])
        assert np.allclose(vecs[k][3:6], expected_torque, rtol=0, atol=1e-12 * mag * 0.1), \
            f"{walls[k]}: wall torque {vecs[k][3:6]} vs {expected_torque}"
        # the atom's torque: a normal force through its centre exerts none
        assert np.all(np.abs(tq[k]) <= 1e-15 * mag * R), f"{walls[k]}: torque {tq[k]}"
    return f"{len(STATIC)} features, worst direction error {worst:.1e}"


# =============================================================================================
# 3. Moving walls
# =============================================================================================

def case_oscillating_plate():
    """A sphere resting on a plate z_p = A (sin(w t + 90 deg) - 1) (it starts at rest at its
    top) with peak acceleration A w^2 = 0.5 g: the contact never opens and the sphere follows."""
    m = mass()
    amp, freq = 0.005, 5.0
    w = 2 * math.pi * freq
    assert amp * w * w < 0.6 * G
    x0 = m * G / KN
    tr = one_sphere("wall_oscillating_plate",
                    f"plane origin 0 0 0 orient 0 0 1 osc-ampl {amp} osc-freq {freq} "
                    "osc-vec 0 0 1 osc-phase 90", (0, 0, R - x0), en=0.5, mus=MUS,
                    gravity=(0, 0, -1), duration=3.0 / freq)
    t, z = tr["t"], tr["x"][:, 2]
    zp = amp * (np.sin(w * t + math.pi / 2) - 1.0)
    ap = -amp * w * w * np.sin(w * t + math.pi / 2)
    assert np.all(tr["nc"] == 1), "the sphere left the plate"
    gap = z - zp
    dx = m * amp * w * w / KN           # the static overlap's variation, m A w^2/kn = 5e-6 m
    # the plate moves 2A = 1 cm; the sphere follows it to within the static overlap variation:
    # the quasi-static overlap m (g + a_p)/kn swings by +-dx about x0, and the start (the
    # plate's acceleration jumps from 0 to -A w^2) excites a ringing of amplitude <= dx that
    # is damped at zeta sqrt(kn/m) = 210/s. (1 + en) dx bounds the step response's overshoot.
    assert np.max(np.abs(gap - (R - x0))) <= 2.0 * dx, \
        f"does not follow: gap deviates by {np.max(np.abs(gap - (R - x0)))} > 2 dx = {2 * dx}"
    assert np.ptp(zp) > 0.99 * 2 * amp, "the plate did not move"
    # once the ringing has died (t > 0.1 s: e^-21), the gap is the quasi-static one,
    # R - m (g + a_p)/kn, to the dynamic corrections: inertia of the spring (w/w_n)^2 = 1e-3
    # of dx and the dashpot's lag 2 zeta w/w_n = 1.4% of dx. 3% of dx.
    late = t > 0.1
    qs = R - m * (G + ap) / KN
    dev = np.max(np.abs(gap[late] - qs[late]))
    assert dev <= 0.03 * dx, f"gap off the quasi-static one by {dev / dx:.3g} dx"
    return (f"plate moves {np.ptp(zp) * 1e3:.1f} mm; gap within "
            f"{np.max(np.abs(gap - (R - x0))) / dx:.2f} dx of R - x0, {dev / dx:.2e} dx of "
            f"quasi-static")


def tumbler(name, ang_speed, mus, duration, kn=4.0e3, nprocs=1):
    """57 spheres of radius 5 mm in a drum (cylinder-infinite, radius 5 cm, axis z, periodic in
    z) under gravity -y, the drum turning at ang_speed. Every step: the fix's force, the bed's
    angular velocity about the axis sum m (r x v)_z / sum m r_perp^2, and sum m |v|."""
    r = 0.005
    lines = []
    for y in (-0.035, -0.024, -0.013):
        for i in range(-3, 4):
            x = 0.011 * i
            if math.hypot(x, y) > 0.044:
                continue
            for z in (-0.011, 0.0, 0.011):
                lines.append(f"create_atoms 1 single {x:.17g} {y:.17g} {z:.17g}")
    m = mass(r)
    tau_pair = pkdtest.contact_time(kn, 0.5, 0.5 * m)
    h = tau_pair / 50.0
    steps = int(math.ceil(duration / h))
    deck = pkdtest.SPHERES_HEAD.replace("boundary f f f", "boundary f f p") + f"""
region box block -0.06 0.06 -0.06 0.06 -0.0165 0.0165
create_box 1 box
{chr(10).join(lines)}
set group all diameter {2 * r:.17g} density {DENSITY:.17g}
velocity all set 0 0 0
pair_style ssdem
pair_coeff * * kn {kn:.17g} en 0.5 et 0.5 mus {mus:.17g} mur 0.05
neighbor {0.2 * r:.17g} bin
fix drum all wall/pkd cylinder-infinite origin 0 0 0 orient 0 0 1 radius 0.05 ang-speed {ang_speed:.17g}
fix g all gravity {G:.17g} vector 0 -1 0
fix 1 all nve/sphere
timestep {h:.17g}
variable lz atom mass*(x*vy-y*vx)
variable iz atom mass*(x*x+y*y)
variable pa atom mass*sqrt(vx*vx+vy*vy+vz*vz)
variable px atom mass*vx
variable py atom mass*vy
variable pz atom mass*vz
compute r all reduce sum v_lz v_iz v_pa v_px v_py v_pz
variable om equal c_r[1]/c_r[2]
variable mt equal mass(all)
fix trace all print 1 "$(step) $(f_drum[1]:%.17g) $(f_drum[2]:%.17g) $(f_drum[3]:%.17g) $(f_drum[6]:%.17g) $(v_om:%.17g) $(c_r[3]:%.17g) $(f_drum[7])" file trace.txt screen no
thermo 0
run {steps}
print "PKD px $(c_r[4]:%.17g)"
print "PKD py $(c_r[5]:%.17g)"
print "PKD pz $(c_r[6]:%.17g)"
print "PKD mtotal $(v_mt:%.17g)"
print "PKD natoms $(count(all))"
"""
    res = pkdtest.run(deck, name, nprocs=nprocs)
    a = np.loadtxt(res.workdir / "trace.txt", comments="#")
    return a, res, h, steps


def case_tumbler_drags_its_bed():
    w = 2.0                      # rad/s: wall speed 0.1 m/s, Froude w^2 R/g = 0.02 (rolling)
    a, res, h, steps = tumbler("wall_tumbler", w, 0.5, 1.5)
    step, fw, torque, om, pabs, nc = a[:, 0], a[:, 1:4], a[:, 4], a[:, 5], a[:, 6], a[:, 7]
    t = step * h
    assert step[0] == 0 and step[-1] == steps and len(step) == steps + 1, "trace not every step"
    assert res["natoms"] == 57, "atoms lost"
    # the bed lands (within ~0.1 s: a 2 cm fall) and is dragged: window means of its angular
    # velocity over 0.05 s
    settled = t >= 0.2
    win = int(round(0.05 / h))
    om_s = om[settled]
    means = np.array([om_s[k:k + win].mean() for k in range(0, len(om_s) - win + 1, win)])
    # (a) it turns the drum's way on average: a bed resting at the bottom would average 0;
    # with friction the drum lifts it until it avalanches back, and the mean stays clearly
    # positive (measured 0.32 w: the avalanches are chaotic, so a margin); asked: 0.15 w
    assert om_s.mean() > 0.15 * w, f"bed mean angular velocity {om_s.mean():.3g} vs drum {w}"
    # (b) while it sticks (a small fill: the bed moves nearly as a rigid body with the wall)
    # it approaches the drum's: some 0.05 s window reaches 90% of w; it cannot be dragged
    # beyond the wall's speed (the wall's friction pulls it towards w and gravity brakes it on
    # the rising side), so no window exceeds w by more than 2% (the window average of a bed
    # that also rolls and rattles).
    assert means.max() > 0.9 * w, f"bed never approaches the drum: max window {means.max():.3g}"
    assert means.max() < 1.02 * w, f"bed faster than the drum: {means.max():.3g}"
    # (c) the bed brakes the drum: the torque the particles exert on it about its axis
    # opposes its rotation on average (it lifts the bed against gravity)
    assert torque[settled].mean() < 0, f"mean torque on the drum {torque[settled].mean():.3g}"
    # and it rests on the drum: its bottom layer (~7 spheres in each of the 3 z-layers) touches
    # it most of the time, fewer while the bed avalanches and bounces (measured mean ~20);
    # 10 on average at least
    assert nc[settled].mean() >= 10, f"the bed is off the drum: {nc[settled].mean()} contacts"
    return (f"bed mean angular velocity {om_s.mean():.3f} (drum {w}), best window "
            f"{means.max():.3f}; mean torque on the drum {torque[settled].mean():.3e} N m")


def check_momentum(fw, h, steps, p_final, p_initial, m_total, gravity_vec, pabs, what):
    """Velocity Verlet (fix nve/sphere) changes the momentum by the trapezoid sum of the forces
    over the steps: P_N - P_0 = h sum'(F_n), F_n = M g - f_ID(n) (pair forces cancel: equal and
    opposite, and the wall's force on the particles is minus f_ID). So the momentum given to
    the wall, h sum' f_ID, equals -(P_N - P_0 - N h M g)."""
    weights = np.ones(len(fw))
    weights[0] = weights[-1] = 0.5
    wall_impulse = h * (weights[:, None] * fw).sum(axis=0)
    gravity_impulse = steps * h * m_total * np.asarray(gravity_vec)
    particles = np.asarray(p_final) - np.asarray(p_initial) - gravity_impulse
    err = np.abs(-wall_impulse - particles)
    # Round-off: each half-step kick v += (h/2m) F rounds v by eps |v| (and m (F/m) != F by
    # eps), each atom's force is a sum of contacts rounded by eps |F|, and the sums here by
    # eps per term: per step at most a few eps (sum m|v| + h sum |F|). Bounded by
    # 8 eps N max(sum m|v|) + the same with the impulses (linear accumulation; a random walk
    # would give sqrt(N) of it).
    bound = 8 * EPS * steps * (pabs.max() + h * np.abs(fw).sum(axis=1).max()
                               + np.linalg.norm(gravity_impulse) / steps)
    assert np.all(err <= bound), f"{what}: momentum mismatch {err} > round-off bound {bound:.2e}"
    return err, wall_impulse, gravity_impulse


def case_tumbler_momentum():
    notes = []
    # on 2 ranks too: the fix's vector is summed over ranks, and atoms (with their wall
    # histories) cross between them as the bed turns
    for nprocs, duration in ((1, 0.6), (2, 0.3)):
        a, res, h, steps = tumbler(f"wall_tumbler_momentum_np{nprocs}", 2.0, 0.5, duration,
                                   nprocs=nprocs)
        fw, pabs = a[:, 1:4], a[:, 6]
        p_final = (res["px"], res["py"], res["pz"])
        err, wall_imp, grav_imp = check_momentum(fw, h, steps, p_final, (0, 0, 0),
                                                 res["mtotal"], (0, -G, 0), pabs,
                                                 f"tumbler on {nprocs} rank(s)")
        # the wall carries the bed's weight: its impulse is most of gravity's (the bed
        # falls for the first ~0.07 s)
        assert -wall_imp[1] > 0.5 * abs(grav_imp[1]), "the drum does not carry the bed"
        notes.append(f"np {nprocs}: wall impulse y {wall_imp[1]:.5g} N s vs gravity "
                     f"{grav_imp[1]:.5g}, mismatch {err.max():.1e} N s")
    return "; ".join(notes)


def case_oscillating_plate_momentum():
    """The same accounting for one sphere on a moving (oscillating) wall, with friction and a
    push along x so that all three components are exercised."""
    m = mass()
    amp, freq = 0.005, 5.0
    x0 = m * G / KN
    vel = (0.05, -0.02, 0.0)
    tr = one_sphere("wall_plate_momentum",
                    f"plane origin 0 0 0 orient 0 0 1 osc-ampl {amp} osc-freq {freq} "
                    "osc-vec 0 0 1 osc-phase 90", (0, 0, R - x0), vel=vel, en=0.5, mus=0.3,
                    gravity=(0, 0, -1), duration=0.2)
    steps = len(tr["t"]) - 1
    p_final = m * tr["v"][-1]
    pabs = m * np.linalg.norm(tr["v"], axis=1)
    err, wall_imp, grav_imp = check_momentum(tr["fw"], tr["h"], steps, p_final, m * np.array(vel),
                                             m, (0, 0, -G), pabs, "oscillating plate")
    assert abs(wall_imp[0]) > 1e-4 * abs(grav_imp[2]), "no tangential impulse exercised"
    return f"mismatch {err.max():.1e} N s of {abs(grav_imp[2]):.3g}"


# =============================================================================================
# 5. Extreme cases
# =============================================================================================

def fixed_perpendicular(n):
    """The source's documented choice (core/wall_geometry.cpp) for a centre on an axis: n x e,
    e the axis of n's smallest component."""
    n = unit(n)
    k = int(np.argmin(np.abs(n)))    # first of equal ones, as the source's <= tests
    e = np.zeros(3)
    e[k] = 1.0
    return unit(np.cross(n, e))


def case_centre_on_wall():
    """Run 0 with centres exactly on a plane, on disk/rectangle/triangle faces, on the axis of
    cylinders thinner than the sphere, at a disk's hole centre and at a shell's centre."""
    big = 2 * R
    tilted = unit((1, 2, 2))
    cases = [
        # (wall, centre, radius, expected unit force direction on the sphere, overlap)
        ("plane origin 0 0 0 orient 0 0 1", (0, 0, 0), R, (0, 0, 1), R),
        ("plane origin 0.01 0.02 0 orient 1 2 2", (0.01, 0.02, 0), R, tilted, R),
        # on the plane but away from its origin: (2, -1, 0) is normal to (1, 2, 2)
        # (in binary this centre is off the plane by ~1e-18 m, on either side: +-orient)
        ("plane origin 0.01 0.02 0 orient 1 2 2", (0.03, 0.01, 0), R, "+-" , R),
        ("disk origin 0 0 0 orient 0 0 1 radius 0.05", (0.01, 0.01, 0), R, (0, 0, 1), R),
        ("rectangle origin 0 0 0 vertex1 0.05 0 0 vertex2 0 0.05 0", (0.02, 0.03, 0), R,
         (0, 0, 1), R),
        ("triangle origin 0 0 0 vertex1 0 0.05 0 vertex2 0.05 0 0", (0.01, 0.01, 0), R,
         (0, 0, -1), R),    # v1 x v2 = -z
        ("triangle origin 0 0 0 vertex1 0 0.05 0 vertex2 0.05 0 0", (0.01, 0.03, 0), R,
         (0, 0, -1), R),
        ("rectangle origin 0 0 0 vertex1 0.05 0 0 vertex2 0 0.05 0", (0.025, 0.025, 0), R,
         (0, 0, 1), R),
        # on the axis: the nearest point is taken at radius Rc along fixed_perpendicular(orient),
        # the sphere pushed away from it
        ("cylinder-infinite origin 0 0 0 orient 0 0 1 radius 0.005", (0, 0, 0.01), R,
         -fixed_perpendicular((0, 0, 1)), R - 0.005),
        ("cylinder-infinite origin 0 0 0 orient 1 2 2 radius 0.005", (0, 0, 0), R,
         -fixed_perpendicular(tilted), R - 0.005),
        ("cylinder-finite origin 0 0 0 orient 0 1 0 radius 0.005 length 0.05", (0, 0.01, 0), R,
         -fixed_perpendicular((0, 1, 0)), R - 0.005),
        # a disk's hole centre: the hole's rim point along fixed_perpendicular
        ("disk origin 0 0 0 orient 0 0 1 radius 0.05 hole-radius 0.005", (0, 0, 0), R,
         -fixed_perpendicular((0, 0, 1)), R - 0.005),
        # a shell's centre: the pole opposite the opening, the sphere pushed towards the opening
        ("shell origin 0 0 0 orient 0 0 1 radius 0.015 open-angle 90", (0, 0, 0), big,
         (0, 0, 1), big - 0.015),
        ("shell origin 0 0 0 orient 1 2 2 radius 0.015 open-angle 0", (0, 0, 0), big,
         tilted, big - 0.015),
    ]
    # overlaps up to R: overlap/error 1 lets them through (the default 0.5 would stop the run).
    # Every case is run and checked; the failures are reported together.
    failures = []
    for k, (wall, centre, radius, expected, overlap) in enumerate(cases):
        f, tq, vecs, res = static_forces(f"wall_extreme_{k}", [wall], [centre], radius=radius,
                                         pair_opts="overlap/warn 1 overlap/error 1")
        f, tq, v = f[0], tq[0], vecs[0]
        if isinstance(expected, str):      # either side of the tilted plane
            expected = tilted if f @ tilted >= 0 else -tilted
        expected = unit(expected)
        if not (np.all(np.isfinite(f)) and np.all(np.isfinite(tq)) and np.all(np.isfinite(v))):
            failures.append(f"{wall} at {centre}: not finite: f {f}, torque {tq}, fix {v}")
            continue
        if "nan" in res.output.lower():
            failures.append(f"{wall} at {centre}: nan in the output")
        mag = np.linalg.norm(f)
        # the documented normal, to round-off (the unit vectors are computed from exact inputs)
        err = np.linalg.norm(f / mag - expected)
        if not err < 1e-12:
            failures.append(f"{wall} at {centre}: force direction {f / mag} vs documented "
                            f"{expected} (|F| = {mag:.6g})")
            continue
        # |F| = kn x exactly: the sphere is at rest, the contact fresh
        if not abs(mag - KN * overlap) <= 1e-12 * KN * overlap:
            failures.append(f"{wall} at {centre}: |F| = {mag!r} vs kn x = {KN * overlap!r}")
        # the fix's vector: minus the force, one contact
        if not (np.all(v[:3] == -f) and v[6] == 1.0):
            failures.append(f"{wall} at {centre}: fix vector {v}")
    if failures:
        raise AssertionError(f"{len(failures)} of {len(cases)} cases:\n  " + "\n  ".join(failures))
    return f"{len(cases)} cases finite with the documented normal"


def case_overlap_beyond_error_stops():
    m = mass()
    # (a) at the start: a centre 0.4 R from a plane (overlap 0.6 R > overlap/error 0.5)
    deck = HEAD.format(b=0.2) + f"""create_atoms 1 single 0 0 {0.4 * R:.17g}
set atom 1 diameter {2 * R:.17g} density {DENSITY:.17g}
pair_style ssdem
pair_coeff * * kn {KN:.17g} en 0.5
fix w all wall/pkd plane origin 0 0 0 orient 0 0 1
fix 1 all nve/sphere
timestep {tau_wall(0.5, m) / 50:.17g}
run 0
print "PKD done 1"
"""
    res = pkdtest.run(deck, "wall_overlap_error_setup", check=False)
    msg = res.error_message()
    assert res.returncode != 0 and "done" not in res.values, "a 0.6 R overlap did not stop"
    assert msg and "wall/pkd" in msg and "overlap" in msg, f"error message: {msg}"
    # (b) during a run, onto a rectangle's face, at h = tau/200 (the overlap grows by at most
    # 0.03 R a step). The peak overlap of an impact at v0 is v0 sqrt(m/kn) = 0.1 R per m/s
    # without damping, about 0.73 of that with en = 0.5 (the damped oscillator's first
    # maximum): 20 m/s would reach ~1.5 R and must stop past the default 0.5 R; 4 m/s reaches
    # ~0.3 R, which must stop under overlap/error 0.2 (the wall honours the pair style's
    # setting) and pass under the default (the control: it is the setting that stops it).
    for name, v0, opts, stops in (("wall_overlap_error_run", 20.0, "", True),
                                  ("wall_overlap_error_custom", 4.0, "overlap/error 0.2", True),
                                  ("wall_overlap_error_control", 4.0, "", False)):
        deck = HEAD.format(b=0.2) + f"""create_atoms 1 single 0.02 0.02 {1.2 * R:.17g}
set atom 1 diameter {2 * R:.17g} density {DENSITY:.17g}
velocity all set 0 0 -{v0}
pair_style ssdem {opts}
pair_coeff * * kn {KN:.17g} en 0.5
fix w all wall/pkd rectangle origin 0 0 0 vertex1 0.05 0 0 vertex2 0 0.05 0
fix 1 all nve/sphere
timestep {tau_wall(0.5, m) / 200:.17g}
run 2000
print "PKD vz $(vz[1]:%.17g)"
"""
        res = pkdtest.run(deck, name, check=False)
        if stops:
            msg = res.error_message()
            assert res.returncode != 0 and "vz" not in res.values, f"{name}: the run did not stop"
            assert msg and "wall/pkd" in msg and "overlap" in msg, f"{name}: error message: {msg}"
        else:
            assert res.returncode == 0, f"{name}: stopped: {res.error_message()}"
            assert res["vz"] > 0, f"{name}: did not bounce"
    return f"stops: {msg}"


if __name__ == "__main__":
    pkdtest.main([case_incline_rolls_without_slipping, case_incline_slides,
                  case_rolling_friction_decelerates, case_rolling_friction_on_incline,
                  case_restitution_on_faces, case_restitution_wall_material,
                  case_edges_rims_corners_rebound, case_edges_rims_corners_force_at_one_step,
                  case_oscillating_plate, case_oscillating_plate_momentum,
                  case_tumbler_drags_its_bed, case_tumbler_momentum,
                  case_centre_on_wall, case_overlap_beyond_error_stops])
