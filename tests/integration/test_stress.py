"""Stress battery: stiff, extreme and careless input for each of the four styles.

For pair_style ssdem, fix wall/pkd, fix hsdem and fix gravity/tree, a table of at least 30 small
decks each: NaN, inf, negative, zero and huge values (literal 'nan', 'inf', '1e400' and inf/NaN
made by variables), zero and huge radii, coincident particles, particles on wall planes, axes,
edges, corners, poles and tree-cell boundaries, 300 m/s impacts, timesteps from tau/200 to
tau/2, theta 0 and 1.5, N = 0, 1 and 2 for the tree. Each case states its outcome:

* `error`: the deck must exit non-zero, not by a signal, within the timeout, with an ERROR whose
  text (the ERROR line with its continuation, and LAMMPS's "Last input line") matches every
  regex given: the command, the keyword and the value;
* `finite`: the deck must run to its end, print no nan or inf (screen output and the dumps of
  the atoms before and after the run), give the warnings listed (if any), and pass the case's
  check: momentum or energy kept to a stated tolerance, or a force against Newton's law.

A hang (no exit within the case's timeout: the whole process group is killed) and a crash (a
signal, or an exit without an ERROR line) fail the case. The cases run on 2 workers. The cases
that other test files already hold (test_bad_input, test_guards, the styles' own tests) are not
repeated here.
"""

import concurrent.futures
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import numpy as np  # noqa: E402

import pkdtest  # noqa: E402

TIMEOUT = 40          # seconds per case: every deck takes under 2 s when it works
WORKERS = 2

DUMP_COLUMNS = "id mass radius x y z vx vy vz fx fy fz omegax omegay omegaz"


def dump(name):
    return f"write_dump all custom {name}.dump {DUMP_COLUMNS} modify format float %.17g\n"


INF = "variable inf equal 1e300*1e300\n"                       # an equal-style inf
NAN_ATOM = "variable nan atom 1e300*1e300-1e300*1e300\n"        # an atom-style NaN
INF_ATOM = "variable infa atom 1e300*1e300\n"                   # an atom-style inf


# LAMMPS's own messages for a number it does not read (utils::numeric): they name the value;
# the command and keyword are in the "Last input line" that follows
def not_a_number(word):
    return r"Expected floating point parameter instead of '%s'" % word


OUT_OF_RANGE = r"Floating point number 1e400 .* is out of range"


class Case:
    def __init__(self, name, style, deck, error=None, check=None, warn=None, nprocs=1,
                 files=None, note=""):
        self.name, self.style, self.deck = name, style, deck
        self.error, self.check, self.warn = error, check, warn or []
        self.nprocs, self.files, self.note = nprocs, files or {}, note


# --------------------------------------------------------------------------------------------
# checks of finite runs: each takes (run, atoms before, atoms after) and raises if wrong

def momentum(atoms):
    return [sum(a["mass"] * a[c] for a in atoms.values()) for c in ("vx", "vy", "vz")]


def momentum_scale(atoms):
    return sum(a["mass"] * math.sqrt(a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2)
               for a in atoms.values())


def kinetic(atoms):
    ke = 0.0
    for a in atoms.values():
        ke += 0.5 * a["mass"] * (a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2)
        ke += 0.2 * a["mass"] * a["radius"] ** 2 * (a["omegax"] ** 2 + a["omegay"] ** 2 +
                                                     a["omegaz"] ** 2)
    return ke


def momentum_kept(tol):
    """Total linear momentum kept to tol of sum m|v| (pair forces are equal and opposite)."""
    def check(r, before, after):
        p0, p1 = momentum(before), momentum(after)
        scale = max(momentum_scale(before), momentum_scale(after), 1e-300)
        d = max(abs(a - b) for a, b in zip(p0, p1)) / scale
        assert d <= tol, f"momentum changed by {d:.3g} of sum m|v| (> {tol:g})"
        return f"momentum kept to {d:.2g}"
    check.what = f"momentum kept to {tol:g} of sum m|v|"
    return check


def energy_kept(tol):
    def check(r, before, after):
        e0, e1 = kinetic(before), kinetic(after)
        d = abs(e1 - e0) / max(e0, 1e-300)
        assert d <= tol, f"kinetic energy {e0!r} -> {e1!r}: {d:.3g} (> {tol:g})"
        return f"energy kept to {d:.2g}"
    check.what = f"kinetic energy kept to {tol:g}"
    return check


def all_of(*checks):
    def check(r, before, after):
        return "; ".join(filter(None, (c(r, before, after) for c in checks)))
    check.what = "; ".join(c.what for c in checks)
    return check


def unmoved(tol=0.0):
    """Every atom where it was and as fast as it was (no force acted)."""
    def check(r, before, after):
        for k, a in before.items():
            for c in ("x", "y", "z", "vx", "vy", "vz"):
                if abs(after[k][c] - a[c]) > tol:
                    raise AssertionError(f"atom {k} {c}: {a[c]!r} -> {after[k][c]!r}")
        return "no force acted"
    check.what = "no force: every atom where it was, as fast"
    return check


def velocity_of(atom, comp, expected, rel):
    def check(r, before, after):
        got = after[atom][comp]
        err = abs(got - expected) / max(abs(expected), 1e-300)
        assert err <= rel, f"atom {atom} {comp} = {got!r}, expected {expected!r} (rel {err:.3g})"
        return f"{comp} = {got:.6g}"
    check.what = f"atom {atom} {comp} = {expected:.6g} to {rel:g}"
    return check


def pushed_along(atom, direction, tol=1e-9):
    """The atom moves away along `direction` (a unit vector): its velocity is parallel to it."""
    def check(r, before, after):
        a = after[atom]
        v = (a["vx"], a["vy"], a["vz"])
        speed = pkdtest.norm(v)
        assert speed > 0.0, f"atom {atom} was not pushed: v = {v}"
        along = pkdtest.dot(v, direction) / speed
        assert along > 1.0 - tol, f"atom {atom} pushed along {v}, not {direction}"
        return f"pushed along {direction}"
    check.what = f"pushed along {tuple(direction)}"
    return check


def pushed_off(atom):
    """The atom was pushed: a finite, non-zero velocity (its direction is the wall's choice)."""
    def check(r, before, after):
        a = after[atom]
        speed = pkdtest.norm((a["vx"], a["vy"], a["vz"]))
        assert speed > 0.0, f"atom {atom} was not pushed"
        return f"pushed off at {speed:.3g}"
    check.what = f"atom {atom} pushed off (a finite normal)"
    return check


def above(atom, comp, bound):
    def check(r, before, after):
        assert after[atom][comp] >= bound, f"atom {atom} {comp} = {after[atom][comp]!r} < {bound!r}"
        return f"{comp} = {after[atom][comp]:.6g} >= {bound:g}"
    check.what = f"atom {atom} {comp} >= {bound:g}"
    return check


def atoms_count(n):
    def check(r, before, after):
        assert len(after) == n, f"{len(after)} atoms, expected {n}"
        return None
    check.what = f"{n} atoms"
    return check


def mass_kept(tol=1e-14):
    def check(r, before, after):
        m0 = sum(a["mass"] for a in before.values())
        m1 = sum(a["mass"] for a in after.values())
        assert abs(m1 - m0) <= tol * m0, f"mass {m0!r} -> {m1!r}"
        return f"mass kept ({len(before)} -> {len(after)} bodies)"
    check.what = f"mass kept to {tol:g}"
    return check


def newton_forces(G=1.0, tol=1e-12, eps=0.0, softening="none"):
    """Each atom's force against the direct sum over the others, written here (Plummer
    softening when asked); tol is relative to the largest force."""
    def check(r, before, after):
        ids = sorted(after)
        x = np.array([[after[i][c] for c in ("x", "y", "z")] for i in ids])
        m = np.array([after[i]["mass"] for i in ids])
        got = np.array([[after[i][c] for c in ("fx", "fy", "fz")] for i in ids])
        d = x[None, :, :] - x[:, None, :]                # d[i, j] = x_j - x_i
        r2 = (d ** 2).sum(-1) + (eps * eps if softening == "plummer" else 0.0)
        safe = np.where(r2 > 0.0, r2, 1.0)
        # (d / r) / r^2: no r^3, which overflows for r ~ 1e150
        unit_over_r2 = np.where(r2[:, :, None] > 0.0,
                                d / np.sqrt(safe)[:, :, None] / safe[:, :, None], 0.0)
        f = G * m[:, None] * (m[None, :, None] * unit_over_r2).sum(1)
        worst = float(np.abs(got - f).max()) if len(ids) else 0.0
        fmax = float(np.abs(f).max()) if len(ids) else 0.0    # (f ~ 1e200: no squares)
        if fmax == 0.0:
            assert worst == 0.0, f"forces {worst!r} where the direct sum is zero"
            return "zero force, as the direct sum"
        assert worst <= tol * fmax, f"force off the direct sum by {worst / fmax:.3g} (> {tol:g})"
        assert fmax < math.inf, "the direct sum overflowed"
        return f"direct sum to {worst / fmax:.2g}"
    check.what = f"forces = direct sum to {tol:g} of the largest"
    return check


def net_force_small(tol):
    """The tree's forces sum to nearly zero (momentum): |sum F| <= tol sum |F|."""
    def check(r, before, after):
        total = [sum(a[c] for a in after.values()) for c in ("fx", "fy", "fz")]
        scale = sum(pkdtest.norm((a["fx"], a["fy"], a["fz"])) for a in after.values())
        d = pkdtest.norm(total) / max(scale, 1e-300)
        assert d <= tol, f"net force {d:.3g} of sum |F| (> {tol:g})"
        return f"net force {d:.2g} of sum |F|"
    check.what = f"|sum F| <= {tol:g} sum |F| (momentum)"
    return check


def separated(a, b, distance, tol=1e-12):
    """Atoms a and b at least `distance` apart (no longer overlapping)."""
    def check(r, before, after):
        d = pkdtest.norm(tuple(after[b][c] - after[a][c] for c in ("x", "y", "z")))
        assert d >= distance * (1.0 - tol), f"atoms {a} and {b} {d!r} apart, < {distance!r}"
        return f"{d:.6g} apart"
    check.what = f"atoms {a}, {b} at least {distance:g} apart"
    return check


def forces_below(bound):
    def check(r, before, after):
        worst = max((pkdtest.norm((a["fx"], a["fy"], a["fz"])) for a in after.values()),
                    default=0.0)
        assert worst <= bound, f"force {worst!r} > {bound!r}"
        return f"largest force {worst:.2g}"
    check.what = f"|F| <= {bound:g}"
    return check


def pkd_value(key, expected, tol):
    def check(r, before, after):
        got = r[key]
        assert abs(got - expected) <= tol * max(abs(expected), 1.0), \
            f"{key} = {got!r}, expected {expected!r}"
        return f"{key} = {got:.6g}"
    check.what = f"{key} = {expected:g}"
    return check


# --------------------------------------------------------------------------------------------
# pair_style ssdem: two spheres of diameter 1 and density 1 (m = pi/6), kn 1e4, lj units

SS_MASS = math.pi / 6.0
SS_TAU = math.pi * math.sqrt(SS_MASS / 2.0 / 1.0e4)      # 0.0161, en = 1

SS_TWO = """\
create_atoms 1 single -0.6 0 0
create_atoms 1 single 0.6 0 0
set type 1 diameter 1.0
set type 1 density 1.0
group a1 id 1
group a2 id 2
velocity a1 set 0.5 0 0
velocity a2 set -0.5 0 0
"""


def ss_deck(atoms=SS_TWO, style="", coeff="kn 1e4", dt=SS_TAU / 50, steps=800, extra="",
            box=3, units="lj"):
    return (f"units {units}\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\n{atoms}pair_style ssdem {style}\npair_coeff * * {coeff}\n"
            f"fix move all nve/sphere\ntimestep {dt!r}\n{extra}"
            f"thermo_style custom step atoms ke pe\nthermo 100\n{dump('init')}run {steps}\n"
            f"{dump('final')}")


def two_at(d, v=0.0, diam=(1.0, 1.0)):
    """Two spheres on the x axis, d apart, approaching at v each."""
    return (f"create_atoms 1 single {-d / 2!r} 0 0\ncreate_atoms 1 single {d / 2!r} 0 0\n"
            f"set atom 1 diameter {diam[0]!r}\nset atom 2 diameter {diam[1]!r}\n"
            f"set type 1 density 1.0\ngroup a1 id 1\ngroup a2 id 2\n"
            f"velocity a1 set {v!r} 0 0\nvelocity a2 set {-v!r} 0 0\n")


# a 300 m/s head-on impact of 1 cm glass-like spheres (si): kn 1e8 keeps the overlap at
# 600 sqrt(mu/kn) = 1.5e-3 m, tau = 2.5e-6 s, h = tau/50; (v h = 1.5e-5 << 0.1 s_min)
SI_MASS = 2500.0 * math.pi / 6.0 * 0.01 ** 3
SI_TAU = math.pi * math.sqrt(SI_MASS / 2.0 / 1.0e8)
SI_TAU_EN = pkdtest.contact_time(1.0e8, 0.5, SI_MASS / 2.0)
SI_IMPACT = """\
create_atoms 1 single -0.0055 0 0
create_atoms 1 single 0.0055 0 0
set type 1 diameter 0.01
set type 1 density 2500
group a1 id 1
group a2 id 2
velocity a1 set 300 0 0
velocity a2 set -300 0 0
"""

# two spheres pressed together by a constant force (a lasting contact, older than tau), the
# first spinning about z: rolling and twisting friction act
SS_PRESSED = SS_TWO.replace("velocity a1 set 0.5 0 0",
                            "velocity a1 set 0 0 0\nset atom 1 omega 0 0 5") \
    .replace("velocity a2 set -0.5 0 0", "velocity a2 set 0 0 0") \
    .replace("create_atoms 1 single -0.6 0 0", "create_atoms 1 single -0.499 0 0") \
    .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.499 0 0") + \
    "fix push1 a1 addforce 1.0 0 0\nfix push2 a2 addforce -1.0 0 0\n"

SSDEM_CASES = [
    # values that are not numbers, or not finite
    Case("ss_kn_inf_literal", "ssdem", ss_deck(coeff="kn inf"),
         error=[r"pair_coeff \* \* kn inf", not_a_number("inf")]),
    Case("ss_kn_1e400", "ssdem", ss_deck(coeff="kn 1e400"),
         error=[r"pair_coeff \* \* kn 1e400", OUT_OF_RANGE]),
    Case("ss_kt_nan_literal", "ssdem", ss_deck(coeff="kn 1e4 kt nan"),
         error=[r"pair_coeff \* \* kn 1e4 kt nan", not_a_number("nan")]),
    Case("ss_mus_inf_variable", "ssdem", ss_deck(coeff="kn 1e4 mus ${inf}", extra="") .replace(
        "pair_style ssdem", INF + "pair_style ssdem"),
         error=[r"pair_coeff \* \* kn 1e4 mus \$\{inf\}", not_a_number("inf")]),
    Case("ss_et_minus_inf", "ssdem", ss_deck(coeff="kn 1e4 et -inf"),
         error=[r"et -inf", not_a_number("-inf")]),
    Case("ss_overlap_warn_nan", "ssdem", ss_deck(style="overlap/warn nan"),
         error=[r"pair_style ssdem overlap/warn nan", not_a_number("nan")]),
    Case("ss_overlap_error_inf", "ssdem", ss_deck(style="overlap/error inf"),
         error=[r"pair_style ssdem overlap/error inf", not_a_number("inf")]),
    Case("ss_overlap_error_zero", "ssdem", ss_deck(style="overlap/error 0"),
         error=[r"Pair style ssdem: overlap/error must lie in \(0,1\], not 0"]),
    Case("ss_overlap_warn_zero", "ssdem", ss_deck(style="overlap/warn 0"),
         error=[r"Pair style ssdem: overlap/warn must lie in \(0,1\], not 0"]),
    # huge and tiny coefficients
    Case("ss_kn_huge", "ssdem", ss_deck(coeff="kn 1e300"),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"kn 1e\+300"]),
    Case("ss_kn_tiny", "ssdem", ss_deck(coeff="kn 1e-300", steps=2000),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error",
                r"kn 1e-300 is too soft"]),
    Case("ss_kt_huge_sliding", "ssdem", ss_deck(
        atoms=SS_TWO.replace("velocity a1 set 0.5 0 0", "velocity a1 set 0.5 0.3 0")
        .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.6 0.2 0"),
        coeff="kn 1e4 kt 1e300 mus 0.5"),
         check=momentum_kept(1e-13),
         note="the Coulomb cap bounds a stiff tangential spring's force"),
    Case("ss_mus_huge", "ssdem", ss_deck(
        atoms=SS_TWO.replace("velocity a1 set 0.5 0 0", "velocity a1 set 0.5 0.3 0")
        .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.6 0.2 0"),
        coeff="kn 1e4 mus 1e300"), check=momentum_kept(1e-13)),
    Case("ss_mur_mut_huge_pressed", "ssdem", ss_deck(
        atoms=SS_PRESSED, coeff="kn 1e4 mus 0.5 mur 1e300 mut 1e300", steps=500),
         check=momentum_kept(1e-13)),
    Case("ss_en_tiny", "ssdem", ss_deck(coeff="kn 1e4 en 1e-300"),
         check=momentum_kept(1e-13), note="overdamped: zeta -> 1, tau stays finite"),
    # timesteps from tau/200 to tau/2, an elastic head-on bounce (en = 1): energy
    Case("ss_h_tau_over_200", "ssdem", ss_deck(dt=SS_TAU / 200, steps=3200),
         check=all_of(momentum_kept(1e-13), energy_kept(1e-4))),
    Case("ss_h_tau_over_50", "ssdem", ss_deck(dt=SS_TAU / 50, steps=800),
         check=all_of(momentum_kept(1e-13), energy_kept(1e-3))),
    Case("ss_h_tau_over_10", "ssdem", ss_deck(dt=SS_TAU / 10, steps=160),
         warn=[r"Pair style ssdem: timestep \S+ exceeds tau/20"],
         check=all_of(momentum_kept(1e-13), energy_kept(2e-2))),
    Case("ss_h_just_above_tau_over_5", "ssdem", ss_deck(dt=SS_TAU / 5 * 1.001, steps=40),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"types 1 1"]),
    Case("ss_h_tau_over_2", "ssdem", ss_deck(dt=SS_TAU / 2, steps=16),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"tau/50"]),
    Case("ss_h_tau_over_2_check_no", "ssdem", ss_deck(style="check no", dt=SS_TAU / 2, steps=16),
         check=momentum_kept(1e-13),
         note="leapfrog stays stable up to omega h = 2; h = tau/2 is omega h = pi/2"),
    Case("ss_h_zero", "ssdem", ss_deck(dt=0.0, steps=10), check=unmoved()),
    # 300 m/s head-on (si): a finite bounce at en 0.5, momentum kept, rebound en * 300
    Case("ss_impact_300", "ssdem", ss_deck(atoms=SI_IMPACT, coeff="kn 1e8 en 0.5", units="si",
                                           box=0.1, dt=SI_TAU_EN / 50, steps=400),
         check=all_of(momentum_kept(1e-13), velocity_of(1, "vx", -150.0, 0.01))),
    Case("ss_impact_300_coarse", "ssdem", ss_deck(atoms=SI_IMPACT, coeff="kn 1e5", units="si",
                                                  box=0.1, dt=2e-6, steps=50),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error",
                r"kn 1e\+05 is too soft"], warn=[r"v_max = 300"]),
    # coincident and touching spheres
    Case("ss_coincident", "ssdem", ss_deck(atoms=two_at(0.0)),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error"]),
    Case("ss_coincident_check_no", "ssdem",
         ss_deck(atoms=two_at(0.0), style="check no overlap/warn 1 overlap/error 1"),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error 1"]),
    Case("ss_three_coincident", "ssdem", ss_deck(
        atoms=two_at(0.0) + "create_atoms 1 single 0 0 0\nset atom 3 diameter 1.0 density 1.0\n"),
         error=[r"Pair style ssdem: atoms \d and \d overlap", r"overlap/error"]),
    Case("ss_nearly_coincident", "ssdem", ss_deck(atoms=two_at(1e-300)),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error"]),
    Case("ss_touching_at_rest", "ssdem", ss_deck(atoms=two_at(1.0)), check=unmoved()),
    # radii
    Case("ss_zero_radius", "ssdem", ss_deck(atoms=two_at(0.8, 0.1, diam=(1.0, 0.0))),
         error=[r"Fix nve/sphere requires extended particles"]),
    Case("ss_zero_radius_nve", "ssdem", ss_deck(atoms=two_at(0.8, 0.1, diam=(1.0, 0.0)))
         .replace("nve/sphere", "nve"), check=momentum_kept(1e-13),
         note="a point inside a sphere: the contact law's limit of a vanishing radius"),
    Case("ss_huge_radius_alone", "ssdem", ss_deck(
        atoms="create_atoms 1 single 0 0 0\nset atom 1 diameter 1e6 density 1.0\n"
              "velocity all set 1 0 0\n", box=1e7, steps=10),
         check=momentum_kept(1e-15)),
    Case("ss_huge_radius_contact", "ssdem", ss_deck(
        atoms=two_at(5.0e5 + 0.5 - 1e-3, 0.0, diam=(1e6, 1.0)), box=1e7, steps=10),
         check=momentum_kept(1e-13), note="the pair's reduced mass is the small sphere's"),
    Case("ss_radius_ratio_1e3", "ssdem", ss_deck(atoms=two_at(0.5006, 0.0, diam=(1.0, 1e-3))),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"types 1 1"]),
    # not finite velocities and positions (atom-style variables make NaN and inf)
    Case("ss_nan_velocity", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 1 vx v_nan\n"),
         error=[r"Pair style ssdem: atom 1 has a velocity or spin that is not finite"]),
    Case("ss_inf_velocity", "ssdem", ss_deck(extra=INF_ATOM + "set atom 2 vy v_infa\n"),
         error=[r"Pair style ssdem: atom 2 has a velocity or spin that is not finite"]),
    Case("ss_nan_position", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 1 x v_nan\n"),
         error=[r"Non-numeric atom coords"], note="LAMMPS's own check, at the setup"),
    # N = 0 and N = 1
    Case("ss_no_atoms", "ssdem", ss_deck(atoms="", steps=10), check=atoms_count(0)),
    Case("ss_one_atom", "ssdem", ss_deck(atoms="create_atoms 1 single 0 0 0\n"
                                               "set atom 1 diameter 1 density 1\n"
                                               "velocity all set 0.1 0 0\n", steps=10),
         check=momentum_kept(0.0)),
    # on 2 ranks: the errors found on one rank end the job cleanly
    Case("ss_coincident_2ranks", "ssdem", ss_deck(atoms=two_at(0.0).replace(
        "create_atoms 1 single 0.0 0 0\ncreate_atoms 1 single 0.0 0 0",
        "create_atoms 1 single 0.001 0 0\ncreate_atoms 1 single 0.001 0 0")),
         error=[r"atoms 1 and 2 overlap", r"overlap/error"], nprocs=2),
    Case("ss_nan_velocity_2ranks", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 2 vx v_nan\n"),
         error=[r"Pair style ssdem: atom 2 has a velocity or spin that is not finite"],
         nprocs=2),
]

# --------------------------------------------------------------------------------------------
# fix wall/pkd: one sphere of diameter 1, density 1 (m = pi/6), kn 1e4 (lj units); against a
# wall mu = m: tau = pi sqrt(m / kn) = 0.0227; h = 4e-4 (tau/57)

W_TAU = math.pi * math.sqrt(SS_MASS / 1.0e4)


def w_deck(wall, pos="0 0 0.6", vel="0 0 -1", style="", coeff="", dt=4e-4, steps=400,
           extra="", units="lj", box=3, diam=1.0, density=1.0):
    return (f"units {units}\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\ncreate_atoms 1 single {pos}\n"
            f"set atom 1 diameter {diam!r} density {density!r}\nvelocity all set {vel}\n"
            f"pair_style ssdem {style}\npair_coeff * * kn {1e8 if units == 'si' else 1e4} {coeff}\n"
            f"fix move all nve/sphere\n{extra}fix w all wall/pkd {wall}\ntimestep {dt!r}\n"
            f"thermo_style custom step atoms ke f_w[3] f_w[7]\nthermo 100\n{dump('init')}"
            f"run {steps}\n{dump('final')}")


PLANE = "plane origin 0 0 0 orient 0 0 1"
LOOSE = "overlap/warn 1 overlap/error 1"    # a centre on a surface overlaps by the radius

WALL_FILES = {"nan.walls": "wall\ntype disk\norigin 0 0 0\norient 0 0 1\nradius nan\n"}

WALL_CASES = [
    # values that are not numbers or not finite, in each kind of keyword
    Case("w_origin_nan", "wall", w_deck("plane origin nan 0 0 orient 0 0 1"),
         error=[r"Fix wall/pkd: value of origin is not a number: nan"]),
    Case("w_orient_inf", "wall", w_deck("plane origin 0 0 0 orient 0 0 inf"),
         error=[r"Fix wall/pkd: value of orient is not a number: inf"]),
    Case("w_radius_1e400", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1e400"),
         error=[r"Fix wall/pkd: value of radius is not a number: 1e400"]),
    Case("w_vertex_inf", "wall", w_deck("rectangle origin 0 0 0 vertex1 inf 0 0 vertex2 0 1 0"),
         error=[r"Fix wall/pkd: value of vertex1 is not a number: inf"]),
    Case("w_velocity_nan", "wall", w_deck(PLANE + " velocity 0 nan 0"),
         error=[r"Fix wall/pkd: value of velocity is not a number: nan"]),
    Case("w_osc_ampl_inf", "wall", w_deck(PLANE + " osc-ampl inf osc-freq 1"),
         error=[r"Fix wall/pkd: value of osc-ampl is not a number: inf"]),
    Case("w_osc_freq_nan", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq nan"),
         error=[r"Fix wall/pkd: value of osc-freq is not a number: nan"]),
    Case("w_osc_phase_1e400", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq 1 osc-phase 1e400"),
         error=[r"Fix wall/pkd: value of osc-phase is not a number: 1e400"]),
    Case("w_ang_speed_inf", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                           "radius 2 ang-speed inf"),
         error=[r"Fix wall/pkd: value of ang-speed is not a number: inf"]),
    Case("w_kn_inf", "wall", w_deck(PLANE + " kn inf"),
         error=[r"Fix wall/pkd: value of kn is not a number: inf"]),
    Case("w_en_1e400", "wall", w_deck(PLANE + " en 1e400"),
         error=[r"Fix wall/pkd: value of en is not a number: 1e400"]),
    Case("w_open_angle_nan", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 2 "
                                            "open-angle nan"),
         error=[r"Fix wall/pkd: value of open-angle is not a number: nan"]),
    Case("w_taper_nan", "wall", w_deck("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 "
                                       "length 2 taper nan"),
         error=[r"Fix wall/pkd: value of taper is not a number: nan"]),
    Case("w_transparency_nan", "wall", w_deck(PLANE + " transparency nan"),
         error=[r"Fix wall/pkd: value of transparency is not a number: nan"]),
    Case("w_file_radius_nan", "wall", w_deck("file nan.walls"), files=WALL_FILES,
         error=[r"Fix wall/pkd: nan\.walls:5: value of radius is not a number: nan"]),
    # zero, negative and degenerate values
    Case("w_disk_radius_zero", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 0"),
         error=[r"Fix wall/pkd: disk: radius must be > 0, not 0"]),
    Case("w_cylinder_radius_zero", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                                  "radius 0"),
         error=[r"Fix wall/pkd: cylinder-infinite: radius must be > 0, not 0"]),
    Case("w_length_zero", "wall", w_deck("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 "
                                         "length 0"),
         error=[r"Fix wall/pkd: cylinder-finite: length must be > 0, not 0"]),
    Case("w_hole_negative", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1 "
                                           "hole-radius -0.1"),
         error=[r"Fix wall/pkd: disk: hole-radius must lie in \[0, radius\), "
                r"not -0\.1 \(radius 1\)"]),
    Case("w_osc_freq_zero", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq 0"),
         error=[r"Fix wall/pkd: osc-ampl needs osc-freq > 0", r"osc-freq 0$"]),
    Case("w_kn_zero", "wall", w_deck(PLANE + " kn 0"),
         error=[r"Fix wall/pkd: kn: kn must be > 0, not 0"]),
    Case("w_et_zero", "wall", w_deck(PLANE + " et 0"),
         error=[r"Fix wall/pkd: et: et must lie in \(0,1\], not 0"]),
    Case("w_mur_negative", "wall", w_deck(PLANE + " mur -1"),
         error=[r"Fix wall/pkd: mur: mur must be >= 0, not -1"]),
    Case("w_rectangle_zero_edge", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                 "vertex2 0 0 0"),
         error=[r"Fix wall/pkd: rectangle: vertex1 and vertex2 must be nonzero vectors"]),
    Case("w_stl_scale_inf", "wall", w_deck("stl tri.stl scale inf"), files={
        "tri.stl": "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                   "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n"},
         error=[not_a_number("inf"),
                r"wall/pkd stl tri\.stl scale inf"]),
    # an orient too small or too large to square: made unit all the same (or refused)
    Case("w_orient_tiny", "wall", w_deck("plane origin 0 0 0 orient 0 0 1e-200"),
         check=all_of(pushed_along(1, (0.0, 0.0, 1.0)), velocity_of(1, "vz", 1.0, 1e-3))),
    Case("w_orient_huge", "wall", w_deck("plane origin 0 0 0 orient 0 0 1e200"),
         check=all_of(pushed_along(1, (0.0, 0.0, 1.0)), velocity_of(1, "vz", 1.0, 1e-3))),
    Case("w_osc_vec_tiny", "wall", w_deck(PLANE + " osc-ampl 0.01 osc-freq 1 osc-vec 0 0 1e-200"),
         check=velocity_of(1, "vz", 1.0991054365141364, 1e-15),
         note="made unit: the rebound off the moving floor is osc-vec 0 0 1's, 1.0991054365141364"),
    # particles on planes, axes, edges, corners, rims and poles
    Case("w_on_plane", "wall", w_deck(PLANE, pos="0 0 0", vel="0 0 0", steps=1),
         error=[r"atom 1 overlaps wall 1 \(plane\) of fix wall/pkd w", r"overlap/error"]),
    Case("w_on_plane_loose", "wall", w_deck(PLANE, pos="0 0 0", vel="0 0 0", style=LOOSE,
                                            steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0)), note="a centre on the plane: orient"),
    Case("w_on_cylinder_axis", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                              "radius 0.4", pos="0 0 0", vel="0 0 0", steps=1),
         check=all_of(pushed_off(1), velocity_of(1, "vz", 0.0, 0.0)),
         note="on the axis: a fixed direction normal to orient"),
    Case("w_on_finite_cylinder_axis", "wall", w_deck("cylinder-finite origin 0 0 0 orient 1 1 0 "
                                                     "radius 0.4 length 2", pos="0 0 0",
                                                     vel="0 0 0", steps=1),
         check=pushed_off(1)),
    Case("w_on_shell_centre", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 0.4",
                                             pos="0 0 0", vel="0 0 0", steps=1),
         check=pushed_off(1), note="the shell's centre: its pole's direction"),
    Case("w_on_shell_pole", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 2 "
                                           "open-angle 90", pos="0 0 -2", vel="0 0 0",
                                           style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, -1.0)), note="on a curved surface: its outward normal"),
    Case("w_on_rectangle_edge", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 vertex2 0 1 0",
                                               pos="0.5 0 0", vel="0 0 0", style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_rectangle_corner", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                 "vertex2 0 1 0", pos="1 1 0", vel="0 0 0",
                                                 style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_beside_rectangle_corner", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                     "vertex2 0 1 0", pos="1.3 1.4 0",
                                                     vel="0 0 0", steps=1),
         check=pushed_along(1, (0.6, 0.8, 0.0)), note="in the plane beyond the corner"),
    Case("w_on_triangle_vertex", "wall", w_deck("triangle origin 0 0 0 vertex1 1 0 0 "
                                                "vertex2 0 1 0", pos="0 1 0", vel="0 0 0",
                                                style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_disk_rim", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1", pos="1 0 0",
                                         vel="0 0 0", style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_hole_centre", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 2 "
                                            "hole-radius 0.4", pos="0 0 0", vel="0 0 0",
                                            steps=1),
         check=all_of(pushed_off(1), velocity_of(1, "vz", 0.0, 0.0)),
         note="the hole's centre: equidistant from its whole rim"),
    # 300 m/s onto a floor (si, 1 cm sphere, kn 1e8): a finite bounce at en 0.5
    Case("w_impact_300", "wall", w_deck(PLANE, pos="0 0 0.0055", vel="0 0 -300",
                                        coeff="en 0.5", units="si", box=0.1,
                                        dt=pkdtest.contact_time(1e8, 0.5, SI_MASS) / 50,
                                        steps=300, diam=0.01, density=2500),
         check=velocity_of(1, "vz", 150.0, 0.01)),
    # huge radius, huge and tiny stiffness, huge speed of the wall
    Case("w_huge_cylinder", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                           "radius 1e8", pos="99999999.4 0 0", vel="1 0 0")
         .replace("region box block -3 3", "region box block 99999990 100000010"),
         check=velocity_of(1, "vx", -1.0, 1e-3)),
    Case("w_huge_sphere", "wall", w_deck(PLANE, pos="0 0 500000.05", vel="0 0 -1", diam=1e6,
                                         density=1.0 / (math.pi / 6.0 * 1e18), box=1e7),
         check=velocity_of(1, "vz", 1.0, 1e-3), note="radius 5e5, mass 1: an elastic bounce"),
    Case("w_ang_speed_huge", "wall", w_deck("rectangle origin -1 -1 0 vertex1 2 0 0 vertex2 0 2 0 "
                                            "ang-speed 1e300", steps=10),
         warn=[r"Pair style ssdem: the fastest sphere .* v_wall = [0-9.]+e\+300"],
         note="a rectangle spun at 1e300 rad/s: its corners' speed warns"),
    Case("w_kn_tiny", "wall", w_deck(PLANE + " kn 1e-300", steps=1000),
         error=[r"atom 1 overlaps wall 1 \(plane\) of fix wall/pkd w", r"overlap/error"]),
    Case("w_kn_huge", "wall", w_deck(PLANE + " kn 1e300"),
         error=[r"Fix wall/pkd w: timestep \S+ exceeds tau/5", r"kn 1e\+300"]),
    Case("w_osc_freq_huge", "wall", w_deck(PLANE + " osc-ampl 1e-3 osc-freq 1e12", steps=10),
         warn=[r"Pair style ssdem: the fastest sphere .* v_wall = 6.28\d*e\+09"]),
    Case("w_zero_radius_point", "wall", w_deck(PLANE, pos="0 0 0.2", diam=0.0, steps=1000)
         .replace("nve/sphere", "nve"),
         check=all_of(velocity_of(1, "vz", -1.0, 0.0), above(1, "z", -0.2 - 1e-12)),
         note="a point (radius 0) touches no wall: it passes through"),
    Case("w_nan_velocity", "wall", w_deck(PLANE, extra=NAN_ATOM + "set atom 1 vz v_nan\n"),
         error=[r"Pair style ssdem: atom 1 has a velocity or spin that is not finite"]),
]

# --------------------------------------------------------------------------------------------
# fix hsdem: spheres of diameter 1 and mass 1, lj units, skin 1

def hs_deck(atoms, args="", dt=0.01, steps=100, extra="", box=5, skin=1.0, walls=""):
    return (f"units lj\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\n{atoms}neighbor {skin!r} bin\n"
            f"neigh_modify delay 0 every 1 check yes\n"
            f"{extra}{walls}fix hs all hsdem {args}\ntimestep {dt!r}\n"
            f"thermo_style custom step atoms ke f_hs[1] f_hs[2] f_hs[3] f_hs[4] f_hs[5]\n"
            f"thermo 50\n{dump('init')}run {steps}\n{dump('final')}"
            f'print "PKD bounces $(f_hs[1])"\nprint "PKD walls $(f_hs[2])"\n'
            f'print "PKD merges $(f_hs[3])"\nprint "PKD collapses $(f_hs[5])"\n')


def hs_atoms(rows):
    """rows: (x y z, vx vy vz, diameter) per atom; mass 1."""
    out = []
    for k, (x, v, d) in enumerate(rows, start=1):
        out.append(f"create_atoms 1 single {x}\nset atom {k} diameter {d!r}\n"
                   f"set atom {k} mass 1.0\n"
                   f"group a{k} id {k}\nvelocity a{k} set {v}\n")
    return "".join(out)


HS_TWO = hs_atoms([("-1 0 0", "1 0 0", 1.0), ("1 0 0", "-1 0 0", 1.0)])
HS_ONE = "create_atoms 1 single 0 0 0\nset atom 1 diameter 1.0\nset atom 1 mass 1.0\n"
HS_BAD = hs_deck(HS_ONE, steps=1)
HS_COINCIDENT = hs_atoms([("0 0 0", "0.5 0 0", 1.0), ("0 0 0", "-0.5 0 0", 1.0)])
HS_ROUGH = "en 1 et 0.5"
HS_FLOOR = "fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1\n"


def hs_bad(args):
    return HS_BAD.replace("fix hs all hsdem ", f"fix hs all hsdem {args}")


def bounces(n):
    def check(r, before, after):
        assert r["bounces"] + r["walls"] >= n, f"{r['bounces']} + {r['walls']} collisions < {n}"
        return None
    check.what = f"at least {n} collisions"
    return check


HSDEM_CASES = [
    # values that are not numbers or not finite
    Case("hs_en_nan", "hsdem", hs_bad("en nan"), error=[r"hsdem en nan", not_a_number("nan")]),
    Case("hs_et_inf", "hsdem", hs_bad("et inf"), error=[r"hsdem et inf", not_a_number("inf")]),
    Case("hs_en_1e400", "hsdem", hs_bad("en 1e400"), error=[r"hsdem en 1e400", OUT_OF_RANGE]),
    Case("hs_G_inf_variable", "hsdem", INF + hs_bad("outcome merge/escape 1 G ${inf}"),
         error=[r"G \$\{inf\}", not_a_number("inf")]),
    Case("hs_G_1e400", "hsdem", hs_bad("outcome merge/escape 1 G 1e400"),
         error=[r"G 1e400", OUT_OF_RANGE]),
    Case("hs_G_zero", "hsdem", hs_bad("outcome merge/escape 1 G 0"),
         error=[r"Fix hsdem: G must be > 0, not 0"]),
    Case("hs_merge_escape_zero", "hsdem", hs_bad("outcome merge/escape 0"),
         error=[r"Fix hsdem: merge/escape F must be > 0, not 0"]),
    Case("hs_merge_escape_nan", "hsdem", hs_bad("outcome merge/escape nan"),
         error=[r"merge/escape nan", not_a_number("nan")]),
    Case("hs_collapse_huge", "hsdem", hs_bad("collapse 1e12"),
         error=[r"collapse 1e12", r"Expected integer parameter instead of '1e12'"]),
    Case("hs_collapse_negative", "hsdem", hs_bad("collapse -5"),
         error=[r"Fix hsdem: collapse must be >= 1, not -5"]),
    # coincident spheres, each overlap policy
    Case("hs_coincident", "hsdem", hs_deck(HS_COINCIDENT, steps=1),
         error=[r"Fix hsdem hs: atoms 1 and 2 overlap by 1 at step 1"]),
    Case("hs_coincident_adjust", "hsdem", hs_deck(HS_COINCIDENT, "overlap adjust", steps=10),
         check=all_of(separated(1, 2, 1.0), momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_coincident_repel", "hsdem", hs_deck(HS_COINCIDENT, "overlap repel", steps=10),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14)),
         note="at r = 0 the pair neither approaches nor separates: they pass through"),
    Case("hs_coincident_ignore", "hsdem", hs_deck(HS_COINCIDENT, "overlap ignore", steps=10),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_coincident_merge", "hsdem", hs_deck(HS_COINCIDENT, "outcome merge overlap repel",
                                                 steps=10),
         check=all_of(mass_kept(), momentum_kept(1e-14), atoms_count(2)),
         note="not merged: at r = 0 they neither approach nor separate, and pass through"),
    Case("hs_coincident_at_rest_adjust", "hsdem", hs_deck(hs_atoms(
        [("0 0 0", "0 0 0", 1.0), ("0 0 0", "0 0 0", 1.0)]), "overlap adjust", steps=10),
         check=all_of(separated(1, 2, 1.0), momentum_kept(1e-14))),
    # radii
    Case("hs_zero_radius", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0.2 0", 1.0),
                                                      ("1 0 0", "-1 0 0", 0.0)]), HS_ROUGH),
         error=[r"Fix hsdem hs: atom 2 has a radius that is not > 0", r"radius > 0"]),
    Case("hs_zero_radius_pair", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0 0", 0.0),
                                                           ("1 0 0", "-1 0 0", 0.0)])),
         error=[r"Fix hsdem hs: atom 1 has a radius that is not > 0"]),
    Case("hs_huge_radius", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1e6),
                                                      ("5e5 0 1e6", "0 0 0", 1.0)]),
                                            box=1e7, steps=10),
         check=momentum_kept(0.0)),
    Case("hs_huge_mass_ratio", "hsdem", hs_deck(HS_TWO + "set atom 1 mass 1e300\n", HS_ROUGH),
         check=all_of(bounces(1), velocity_of(2, "vx", 3.0, 1e-12))),
    # 300 m/s
    Case("hs_impact_300", "hsdem", hs_deck(hs_atoms([("-1 0 0", "300 0 0", 1.0),
                                                     ("1 0 0", "-300 0 0", 1.0)]), dt=1e-3,
                                           skin=1.0, steps=10),
         check=all_of(bounces(1), momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_impact_300_small_skin", "hsdem", hs_deck(hs_atoms([("-1 0 0", "300 0 0", 1.0),
                                                                ("1 0 0", "-300 0 0", 1.0)]),
                                                      dt=1e-3, skin=0.1, steps=10),
         error=[r"Fix hsdem: an atom moves 0.3 in one step; "
                r"the neighbor skin must be at least 0.6"]),
    Case("hs_impact_300_wall", "hsdem", hs_deck(hs_atoms([("0 0 1", "0 0 -300", 1.0)]),
                                                "walls floor", dt=1e-3, walls=HS_FLOOR, steps=10),
         check=all_of(bounces(1), velocity_of(1, "vz", 300.0, 1e-14))),
    # many events in one step (h long against the flights), inelastic collapse
    Case("hs_cradle_one_step", "hsdem", hs_deck(hs_atoms(
        [("-3 0 0", "1 0 0", 1.0), ("-1.5 0 0", "0 0 0", 1.0), ("0 0 0", "0 0 0", 1.0),
         ("1.5 0 0", "0 0 0", 1.0), ("3 0 0", "0 0 0", 1.0)]), dt=2.5, skin=5.0, steps=1),
         check=all_of(bounces(4), momentum_kept(1e-14), energy_kept(1e-14),
                      velocity_of(5, "vx", 1.0, 1e-14))),
    Case("hs_en0_collapse", "hsdem", hs_deck(hs_atoms(
        [("-1.2 0 0", "1 0 0", 1.0), ("0 0 0", "0 0 0", 1.0), ("1.2 0 0", "-1 0 0", 1.0)]),
        "en 0", steps=50), check=momentum_kept(1e-14)),
    Case("hs_en0_on_floor", "hsdem", hs_deck(hs_atoms([("0 0 0.6", "0 0 0", 1.0)]),
                                             "en 0 walls floor", walls=HS_FLOOR,
                                             extra="fix grav all gravity 1 vector 0 0 -1\n",
                                             steps=200),
         check=above(1, "z", 0.5 - 1e-9)),
    # spheres on hard walls' planes, axes, edges and corners
    Case("hs_on_plane", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]), "walls floor",
                                         walls=HS_FLOOR, steps=1),
         error=[r"Fix hsdem hs: atom 1 overlaps wall 1 \(plane\) of fix wall/pkd floor by 0.5"]),
    Case("hs_on_plane_repel", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 -1", 1.0)]),
                                               "overlap repel walls floor", walls=HS_FLOOR,
                                               steps=5),
         check=velocity_of(1, "vz", 1.0, 1e-14)),
    Case("hs_on_cylinder_axis", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]),
                                                 "overlap repel walls can",
                                                 walls="fix can all wall/pkd cylinder-infinite "
                                                       "origin 0 0 0 orient 0 0 1 radius 0.4\n",
                                                 steps=5), check=momentum_kept(0.0)),
    Case("hs_on_shell_centre", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]),
                                                "overlap repel walls ball",
                                                walls="fix ball all wall/pkd shell origin 0 0 0 "
                                                      "orient 0 0 1 radius 0.4\n", steps=5),
         check=momentum_kept(0.0)),
    Case("hs_to_rectangle_edge", "hsdem", hs_deck(hs_atoms([("0.5 -0.5 0", "0 1 0", 1.0)]),
                                                  "walls plate",
                                                  walls="fix plate all wall/pkd rectangle "
                                                        "origin 0 0 0 vertex1 1 0 0 "
                                                        "vertex2 0 0 1\n",
                                                  dt=0.01, steps=50),
         check=all_of(bounces(1), energy_kept(1e-14))),
    Case("hs_to_rectangle_corner", "hsdem", hs_deck(hs_atoms([("-0.6 -0.8 0", "0.6 0.8 0", 1.0)]),
                                                    "walls plate",
                                                    walls="fix plate all wall/pkd rectangle origin "
                                                          "0 0 0 vertex1 1 0 0 vertex2 0 1 0\n",
                                                    steps=100),
         check=all_of(bounces(1), energy_kept(1e-14))),
    Case("hs_touching_at_rest", "hsdem", hs_deck(hs_atoms([("-0.5 0 0", "0 0 0", 1.0),
                                                           ("0.5 0 0", "0 0 0", 1.0)])),
         check=unmoved()),
    Case("hs_grazing", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0 0", 1.0),
                                                  ("1 1 0", "-1 0 0", 1.0)]), "en 1 et -1"),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14)),
         note="impact parameter exactly the contact distance: u_n = 0"),
    # not finite velocities
    Case("hs_nan_velocity", "hsdem", hs_deck(HS_TWO, extra=NAN_ATOM + "set atom 1 vx v_nan\n"),
         error=[r"Fix hsdem hs: atom 1 has a position or velocity that is not finite"]),
    Case("hs_inf_velocity", "hsdem", hs_deck(HS_TWO, extra=INF_ATOM + "set atom 2 vy v_infa\n"),
         error=[r"Fix hsdem hs: atom 2 has a position or velocity that is not finite"]),
    # N = 0 and 1; 2 ranks
    Case("hs_no_atoms", "hsdem", hs_deck("", steps=10), check=atoms_count(0)),
    Case("hs_one_atom", "hsdem", hs_deck(hs_atoms([("0 0 0", "0.1 0 0", 1.0)]), steps=10),
         check=momentum_kept(0.0)),
    Case("hs_impact_300_2ranks", "hsdem", hs_deck(hs_atoms([("-1 0.1 0", "300 0 0", 1.0),
                                                            ("1 -0.1 0", "-300 0 0", 1.0)]),
                                                  HS_ROUGH, dt=1e-3, steps=10),
         check=all_of(bounces(1), momentum_kept(1e-14)), nprocs=2),
    Case("hs_G_huge_merge", "hsdem", hs_deck(HS_TWO, "outcome merge/escape 1 G 1e300"),
         check=all_of(mass_kept(), momentum_kept(1e-14), atoms_count(1))),
]

# --------------------------------------------------------------------------------------------
# fix gravity/tree: point masses (atom_style sphere, diameter 0.01), G = 1, lj units; forces
# at run 0 against the direct sum


def g_deck(points, args="", masses=None, box=10, extra="", steps=0, boundary="f f f", dt=0.001):
    lines = [f"units lj\natom_style sphere\natom_modify map array\nboundary {boundary}\n"
             f"region box block {-box} {box} {-box} {box} {-box} {box}\ncreate_box 1 box\n"]
    for k, p in enumerate(points, start=1):
        m = masses[k - 1] if masses else 1.0
        lines.append(f"create_atoms 1 single {p}\nset atom {k} diameter 0.01\n"
                     f"set atom {k} mass {m!r}\n")
    lines.append(f"{extra}fix g all gravity/tree {args}\nfix_modify g energy yes\n"
                 f"thermo_style custom step atoms pe f_g\nthermo_modify format float %.17g\n")
    if steps:
        lines.append(f"fix move all nve\ntimestep {dt!r}\n{dump('init')}run {steps}\n")
    else:
        lines.append(f"{dump('init')}run 0\n")
    lines.append(f'print "PKD energy $(f_g:%.17g)"\n{dump("final")}')
    return "".join(lines)


G_BAD = g_deck(["0 0 0", "1 0 0"])


def g_cloud(args, n=800):
    """n atoms of unit mass at random in a unit cube (the tree opens cells: multipoles act)."""
    return g_deck([], args, extra=f"region cube block 0 1 0 1 0 1\ncreate_atoms 1 random {n} "
                  "5817 cube\nset type 1 diameter 0.01\nset type 1 mass 1.0\n")


def g_bad(args):
    return G_BAD.replace("fix g all gravity/tree ", f"fix g all gravity/tree {args}")


LATTICE3 = [f"{x} {y} {z}" for x in (0, 1, 2) for y in (0, 1, 2) for z in (0, 1, 2)]
LATTICE4 = [f"{x} {y} {z}" for x in range(4) for y in range(4) for z in range(4)]
SCATTER = [f"{0.37 * k % 1.9 - 0.9:.6f} {0.71 * k % 1.7 - 0.8:.6f} {0.53 * k % 1.3 - 0.6:.6f}"
           for k in range(1, 41)]
LINE = [f"{0.3 * k:.1f} 0 0" for k in range(12)]
PLANE_PTS = [f"{k % 5} {k // 5} 0" for k in range(25)]
SAME = ["0.5 0.5 0.5"] * 20


def zero_forces(r, before, after):
    worst = max((abs(a[c]) for a in after.values() for c in ("fx", "fy", "fz")), default=0.0)
    assert worst == 0.0, f"force {worst!r}, expected 0"
    return "zero forces"


zero_forces.what = "every force exactly 0"


GRAVITY_CASES = [
    # values that are not numbers or not finite, zero and out of range
    Case("g_G_inf_literal", "gravity", g_bad("G inf"),
         error=[r"gravity/tree G inf", not_a_number("inf")]),
    Case("g_G_nan", "gravity", g_bad("G nan"), error=[r"gravity/tree G nan", not_a_number("nan")]),
    Case("g_G_1e400", "gravity", g_bad("G 1e400"), error=[r"gravity/tree G 1e400", OUT_OF_RANGE]),
    Case("g_G_inf_variable", "gravity", INF + g_bad("G ${inf}"),
         error=[r"gravity/tree G \$\{inf\}", not_a_number("inf")]),
    Case("g_G_zero", "gravity", g_bad("G 0"), error=[r"Fix gravity/tree: G must be > 0, not 0"]),
    Case("g_theta_nan", "gravity", g_bad("theta nan"), error=[r"theta nan", not_a_number("nan")]),
    Case("g_theta_inf", "gravity", g_bad("theta inf"), error=[r"theta inf", not_a_number("inf")]),
    Case("g_theta_above_1p5", "gravity", g_bad("theta 1.5000001"),
         error=[r"Fix gravity/tree: theta must be in \[0, 1.5\], not 1.5000001"]),
    Case("g_eps_1e400", "gravity", g_bad("softening plummer eps 1e400"),
         error=[r"eps 1e400", OUT_OF_RANGE]),
    Case("g_eps_nan", "gravity", g_bad("softening spline eps nan"),
         error=[r"eps nan", not_a_number("nan")]),
    Case("g_bucket_257", "gravity", g_bad("bucket 257"),
         error=[r"Fix gravity/tree: bucket must be 1 to 256, not 257"]),
    Case("g_bucket_huge", "gravity", g_bad("bucket 1e400"),
         error=[r"bucket 1e400", r"Expected integer parameter instead of '1e400'"]),
    Case("g_replicas_zero", "gravity", g_bad("replicas 0"),
         error=[r"Fix gravity/tree: replicas must be 1 to 4, not 0"]),
    Case("g_order_nan", "gravity", g_bad("order nan"),
         error=[r"order nan", r"Expected integer parameter instead of 'nan'"]),
    # N = 0, 1, 2
    Case("g_no_atoms", "gravity", g_deck([]), check=pkd_value("energy", 0.0, 0.0)),
    Case("g_one_atom", "gravity", g_deck(["0.3 0.2 0.1"]),
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_empty_dynamic_group", "gravity", g_deck(["0 0 0", "1 0 0"], extra=(
        "variable far atom x>5\ngroup far dynamic all var far\n")).replace(
        "fix g all gravity/tree", "fix g far gravity/tree"),
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_one_atom_2ranks", "gravity", g_deck(["0.3 0.2 0.1"]), nprocs=2,
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_two_theta0", "gravity",
         g_deck(["0 0 0", "1.5 0.5 -0.25"], "theta 0", masses=[1.0, 3.0]),
         check=all_of(newton_forces(tol=1e-12),
                      pkd_value("energy", -3.0 / math.sqrt(2.5625), 1e-14))),
    Case("g_two_default_theta", "gravity", g_deck(["0 0 0", "1.5 0.5 -0.25"], masses=[1.0, 3.0]),
         check=newton_forces(tol=2e-7), note="theta > 0: particle terms in single precision"),
    Case("g_two_theta0_2ranks", "gravity", g_deck(["-2 0 0", "3 0.5 0"], "theta 0"), nprocs=2,
         check=newton_forces(tol=1e-12)),
    Case("g_two_huge_distance", "gravity", g_deck(["-1e10 0 0", "1e10 1 0"], "theta 0", box=2e10),
         check=newton_forces(tol=1e-12)),
    Case("g_two_tiny_distance", "gravity", g_deck(["0 0 0", "1e-100 0 0"], "theta 0"),
         check=newton_forces(tol=1e-12)),
    Case("g_huge_coordinates", "gravity", g_deck(["-1e150 0 0", "1e150 0 0", "0 3e149 0"],
                                                 "theta 0.5", box=2e150),
         check=newton_forces(tol=1e-6)),
    Case("g_two_huge_masses", "gravity",
         g_deck(["0 0 0", "1 1 0"], "theta 0", masses=[1e100, 1e100]),
         check=newton_forces(tol=1e-12)),
    # theta 0 and 1.5
    Case("g_theta0_direct_sum", "gravity", g_deck(SCATTER, "theta 0"),
         check=newton_forces(tol=1e-12)),
    Case("g_theta1p5", "gravity", g_cloud("theta 1.5"),
         check=all_of(newton_forces(tol=0.1), net_force_small(1e-2))),
    Case("g_theta1p5_order0_bucket1", "gravity", g_cloud("theta 1.5 order 0 bucket 1"),
         check=all_of(newton_forces(tol=0.5), net_force_small(0.1))),
    Case("g_theta0_cloud", "gravity", g_cloud("theta 0"), check=newton_forces(tol=1e-12)),
    # atoms on the tree's cell boundaries (midpoint splits through lattice planes), on a line,
    # in a plane
    Case("g_lattice_on_cell_boundaries", "gravity", g_deck(LATTICE3, "theta 0.5 bucket 1"),
         check=newton_forces(tol=1e-5)),
    Case("g_lattice_theta0", "gravity", g_deck(LATTICE4, "theta 0 bucket 2"),
         check=newton_forces(tol=1e-12)),
    Case("g_atoms_on_a_line", "gravity", g_deck(LINE, "theta 0.7 bucket 1"),
         check=all_of(newton_forces(tol=1e-5), net_force_small(1e-5))),
    Case("g_atoms_in_a_plane", "gravity", g_deck(PLANE_PTS, "theta 0.7 bucket 2"),
         check=newton_forces(tol=1e-5)),
    # coincident atoms
    Case("g_coincident_no_softening", "gravity", g_deck(["0 0 0", "0 0 0", "1 0 0"]),
         error=[r"Fix gravity/tree g: atoms \d and \d are at the same position", r"softening"]),
    Case("g_coincident_plummer", "gravity", g_deck(["0 0 0", "0 0 0", "1 0 0"],
                                                   "theta 0 softening plummer eps 0.1"),
         check=newton_forces(tol=1e-12, eps=0.1, softening="plummer")),
    Case("g_twenty_coincident_spline", "gravity", g_deck(SAME + ["2 2 2"],
                                                         "softening spline eps 0.1"),
         check=net_force_small(1e-6), note="20 atoms > bucket 16 at one point"),
    Case("g_twenty_coincident_bucket1", "gravity",
         g_deck(SAME, "softening plummer eps 0.1 bucket 1"),
         check=zero_forces),
    Case("g_eps_huge", "gravity", g_deck(SCATTER, "softening spline eps 1e300"),
         check=zero_forces),
    # not finite positions, periodic boundaries, orbits at coarse steps
    Case("g_nan_position", "gravity", g_deck(["0 0 0", "1 0 0"],
                                             extra=NAN_ATOM + "set atom 1 x v_nan\n"),
         error=[r"Non-numeric atom coords"], note="LAMMPS's own check, at the setup"),
    # one atom in a periodic box feels its images' pull, which cancels by symmetry; the
    # Ewald expansion about the box centre leaves a residue that grows towards the corners and
    # falls with replicas (measured 3.8e-3 and 2.1e-5 of G m^2 / L^2 * 4 here, L = 2)
    Case("g_ewald_one_atom_at_centre", "gravity", g_deck(["0 0 0"], "periodic ewald theta 0.5",
                                                         box=1, boundary="p p p"),
         check=forces_below(1e-6), note="tests/unit/test_gravity_ewald.cpp's bound"),
    Case("g_ewald_one_atom_on_corner", "gravity", g_deck(["-1 -1 -1"], "periodic ewald theta 0.5",
                                                         box=1, boundary="p p p"),
         check=forces_below(5e-3), note="the expansion's residue, replicas 1"),
    Case("g_ewald_one_atom_on_corner_r3", "gravity", g_deck(["-1 -1 -1"], "periodic ewald "
                                                            "theta 0.5 replicas 3", box=1,
                                                            boundary="p p p"),
         check=forces_below(5e-5), note="the expansion's residue, replicas 3"),
    Case("g_orbit_h_over_2", "gravity", g_deck(["-0.5 0 0", "0.5 0 0"], "theta 0",
                                               extra="velocity all set 0 0 0\ngroup b id 2\n"
                                                     "group a id 1\n"
                                                     "velocity a set 0 -0.7071067811865476 0\n"
                                                     "velocity b set 0 0.7071067811865476 0\n",
                                               steps=4, dt=math.pi / 1.4142135623730951 / 2),
         check=momentum_kept(1e-14), note="a circular orbit at h = T/2"),
]


# --------------------------------------------------------------------------------------------
# the runner

_NUMBER_NOT_FINITE = re.compile(r"(?<![A-Za-z])[-+]?(nan|inf)(?![A-Za-z])", re.I)


def run_case(case):
    """Runs a case in its own process group; returns (Run or None, hang description or None)."""
    workdir = pkdtest.WORK / "stress" / case.name
    workdir.mkdir(parents=True, exist_ok=True)
    for stale in workdir.glob("*.dump"):
        stale.unlink()
    (workdir / "in.deck").write_text(case.deck)
    for fname, text in case.files.items():
        (workdir / fname).write_text(text)
    cmd = [str(pkdtest.LMP), "-in", "in.deck", "-log", "log.lammps", "-nocite"]
    if case.nprocs > 1:
        cmd = [str(pkdtest.MPIRUN)] + pkdtest.MPIRUN_ARGS + ["-np", str(case.nprocs)] + cmd
    proc = subprocess.Popen(cmd, cwd=workdir, env=pkdtest.env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return None, f"hung (no exit within {TIMEOUT} s)"
    done = subprocess.CompletedProcess(cmd, proc.returncode, out, err)
    return pkdtest.Run(done, workdir), None


def error_problem(case, r):
    if r.returncode == 0:
        return f"accepted (returncode 0); expected an ERROR matching {case.error}"
    if pkdtest.crashed(r.returncode):
        return f"crashed (returncode {r.returncode})\n{r.output[-1500:]}"
    text = r.error_text()
    if text is None:
        return f"returncode {r.returncode} but no ERROR line\n{r.output[-1500:]}"
    last = [l.strip() for l in r.output.splitlines() if l.startswith("Last input line")]
    text = " ".join([text] + last[:1])
    missing = [p for p in case.error if not re.search(p, text, re.I)]
    if missing:
        return f"ERROR does not match {missing}: {text}"
    return None


def finite_problem(case, r):
    if r.returncode != 0:
        return (f"failed (returncode {r.returncode}): {r.error_text()}\n"
                + ("" if r.error_text() else r.output[-1500:]))
    bad = [l for l in r.output.splitlines() if _NUMBER_NOT_FINITE.search(l)]
    if bad:
        return f"nan or inf in the output: {bad[:3]}"
    for w in case.warn:
        if not any(re.search(w, l) for l in r.output.splitlines() if "WARNING" in l):
            return f"no WARNING matching {w!r}"
    atoms = {}
    for which in ("init", "final"):
        path = r.workdir / f"{which}.dump"
        if not path.exists():
            return f"no {which}.dump"
        atoms[which] = pkdtest.read_atoms(path) if path.read_text().count("\n") > 9 else {}
        for k, a in atoms[which].items():
            for col, v in a.items():
                if not math.isfinite(v):
                    return f"{which}.dump: atom {k} {col} = {v}"
    if case.check:
        try:
            case.measured = case.check(r, atoms["init"], atoms["final"])
        except AssertionError as e:
            return str(e)
    return None


def judge(case):
    start = time.monotonic()
    r, hang = run_case(case)
    seconds = time.monotonic() - start
    if hang:
        return case, hang, seconds
    if case.error:
        return case, error_problem(case, r), seconds
    return case, finite_problem(case, r), seconds


ALL_CASES = SSDEM_CASES + WALL_CASES + HSDEM_CASES + GRAVITY_CASES


def run_battery(cases):
    problems = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=WORKERS) as pool:
        for case, problem, seconds in pool.map(judge, cases):
            status = "ok  " if problem is None else "FAIL"
            detail = problem or getattr(case, "measured", None)
            print(f"  {status} {case.name} ({seconds:.1f} s)"
                  + (f": {detail}" if detail else ""), flush=True)
            if problem:
                problems.append(f"{case.name}: {problem}")
    return problems


def make_style_test(style):
    cases = [c for c in ALL_CASES if c.style == style]

    def test():
        assert len(cases) >= 30, f"{style}: only {len(cases)} cases"
        problems = run_battery(cases)
        if problems:
            raise AssertionError(f"{len(problems)} of {len(cases)} {style} cases:\n"
                                 + "\n".join(problems))
        errors = sum(1 for c in cases if c.error)
        return f"{len(cases)} cases: {errors} clear ERRORs, {len(cases) - errors} finite runs"
    test.__name__ = f"test_{style}_stress"
    return test


STYLE_TITLES = {"ssdem": "pair_style ssdem", "wall": "fix wall/pkd", "hsdem": "fix hsdem",
                "gravity": "fix gravity/tree"}


def readable(pattern):
    """A regex of an expected message as text for the docs."""
    text = re.sub(r"\\S\+|\.\*|\[0-9\.\]\+|\\d\*", "...", pattern)
    text = text.replace("\\d", "N").replace("\\b", "").replace("\\", "")
    return text.replace("|", " or ")


def doc_table():
    """The docs/accuracy.md table of the cases (python test_stress.py --doc)."""
    out = []
    for style, title in STYLE_TITLES.items():
        cases = [c for c in ALL_CASES if c.style == style]
        out += [f"**{title}** ({len(cases)} cases)", "", "| case | outcome |", "|---|---|"]
        for c in cases:
            if c.error:
                what = "ERROR: " + " / ".join(f"`{readable(p)}`" for p in c.error)
            else:
                what = "finite" + (": " + c.check.what if c.check else "")
                if c.warn:
                    what += "; WARNING: " + " / ".join(f"`{readable(p)}`" for p in c.warn)
            if c.note:
                what += f" ({c.note})"
            what = what.replace("|", "\\|")    # (a table cell)
            ranks = " (2 ranks)" if c.nprocs > 1 else ""
            out.append(f"| `{c.name}`{ranks} | {what} |")
        out.append("")
    return "\n".join(out)


def test_accuracy_page_lists_these_cases():
    """docs/accuracy.md's extreme section holds the tables as doc_table() writes them now."""
    page = (pkdtest.ROOT / "docs" / "accuracy.md").read_text()
    section = page.split("<!-- section: extreme")[1].split("<!-- end section: extreme")[0]
    assert doc_table() in section, ("docs/accuracy.md's tables differ from the cases: paste "
                                    "'python tests/integration/test_stress.py --doc' there")
    return f"{len(ALL_CASES)} cases in docs/accuracy.md"


if __name__ == "__main__":
    if "--doc" in sys.argv:
        print(doc_table())
        sys.exit(0)
    names = {c.name for c in ALL_CASES}
    assert len(names) == len(ALL_CASES), "two cases share a name"
    only = [a for a in sys.argv[1:] if not a.startswith("-")]
    if only:
        sys.exit(1 if run_battery([c for c in ALL_CASES if any(re.search(o, c.name) for o in only)])
                 else 0)
    pkdtest.main([make_style_test(s) for s in ("ssdem", "wall", "hsdem", "gravity")]
                 + [test_accuracy_page_lists_these_cases])
