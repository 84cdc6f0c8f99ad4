#!/usr/bin/env python3
"""pkddem accuracy of pair_style ssdem and fix wall/pkd against h/tau and against cost.

Measures, for h = tau/N (N in --divisions, default 5 10 20 50 100 200), against analytic
references (docs/accuracy.md, sections "pair_style ssdem" and "fix wall/pkd", says what each
reference is and why it is exact):

  ssdem (the pair style)
    (a) normal restitution |e - en|/en of a head-on collision of two equal spheres: the
        measurement of bench/run_ssdem_bench.py (run_collisions, imported: one piece of code);
    (b) an oblique impact in the sliding regime onto a fixed sphere of radius 1e4 m (flat):
        the tangential impulse against mus times the normal impulse (Walton's sliding regime,
        the hard-sphere limit), the spin and the contact point's tangential restitution against
        the hard-sphere values (hard_sphere.h's formulas, beta = 2/7, with the eps_t that the
        Coulomb limit gives);
    (c) the friction angle: a sphere that cannot roll (fix nve: its spin held at zero) on the
        fixed sphere's top while gravity tilts slowly: tan(angle at the first slip) against mus;
    (d) rolling deceleration of a sphere rolling on the fixed sphere's top with mur, against
        a = g mur (R*/l) / (1 + I/(m l^2));
    (e) a bulk quantity: the slope angle of a heap left by a collapsing column of 600 beads
        (bench/accuracy/in.pile), against its value at the smallest h (no analytic value).
  walls (fix wall/pkd), for each wall type where the geometry allows:
    (a) head-on restitution, (c) friction angle, (d) rolling deceleration; and the plane's
    restitution with the contact begun at --phases points of a step (its worst case).

Cost: the LAMMPS Loop time (x its % CPU use) per simulated second of the run that measured each
value, and tau/h steps per contact. Runs one rank, serially; each run in bench/accuracy/work/
(git-ignored). Writes bench/results/accuracy_ssdem.md, accuracy_ssdem_error_vs_h.png,
accuracy_ssdem_error_vs_cost.png, accuracy_walls.png.

Usage: .venv/bin/python bench/accuracy/run_ssdem_accuracy.py [--divisions 5 10 20 50 100 200]
       [--pile-seeds 3] [--phases 12] [--skip-walls]
(591 s on the 2 shared cores at load 4-5, 374 s of it the heap's 18 runs)
"""

import argparse
import math
import os
import re
import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
BENCH = HERE.parent
ROOT = BENCH.parent
sys.path.insert(0, str(BENCH))
from benchlib import cpu_name, git_commit_marked, log_runs, plugin_snapshot  # noqa: E402
import run_ssdem_bench  # noqa: E402  (the head-on restitution measurement)

LMP = ROOT / "bin" / "lmp"
PLUGIN = "pkddemplugin.so"
WORK = HERE / "work"
RESULTS = BENCH / "results"
WALL_DECK = HERE / "in.wall_sphere"
PAIR_DECK = HERE / "in.pair_sphere"
PILE_DECK = HERE / "in.pile"

R = 0.01            # m, the sphere
RHO = 2500.0        # kg/m^3
KN = 1.0e4          # N/m
KT = 2.0 / 7.0 * KN
G = 9.81
RB = 1.0e4          # m: the fixed sphere that is the pair style's "plane"


def mass(r=R):
    return RHO * 4.0 / 3.0 * math.pi * r ** 3


def zeta(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def contact_time(kn, en, mu):
    return math.pi * math.sqrt(mu / kn) / math.sqrt(1.0 - zeta(en) ** 2)


class Refused(Exception):
    """The run stopped with a LAMMPS ERROR (the timestep guard refuses h > tau/5)."""


def parse_cost(text):
    """Summed Loop time (s), CPU time (Loop x % CPU use), steps and atoms (the last run's) of a
    log's runs with steps (a "run 0" prints no CPU use)."""
    runs = [run for run in log_runs(text) if run["cpu"] is not None]
    return {"loop": sum(run["loop"] for run in runs),
            "cpu": sum(run["loop"] * run["cpu"] / 100.0 for run in runs),
            "steps": sum(run["steps"] for run in runs), "atoms": runs[-1]["atoms"] if runs else 0}


def lammps(deck, name, params=None, variables=None):
    """Runs a deck in WORK/name; params go into a file the deck includes first (they may be
    negative, which -var cannot pass). Returns (log text, workdir)."""
    wd = WORK / name
    wd.mkdir(parents=True, exist_ok=True)
    for old in ("trace.txt", "final.txt", "log.lammps"):
        (wd / old).unlink(missing_ok=True)
    cmd = [str(LMP), "-in", str(deck), "-log", "log.lammps", "-screen", "none", "-nocite"]
    if params is not None:
        lines = []
        for key, value in params.items():
            if isinstance(value, str) and " " in value:
                value = f'"{value}"'
            elif isinstance(value, float):
                value = f"{value:.17g}"
            lines.append(f"variable {key} index {value}")
        (wd / "params.lmp").write_text("\n".join(lines) + "\n")
        cmd += ["-var", "params", "params.lmp"]
    for key, value in (variables or {}).items():
        cmd += ["-var", key, str(value)]
    for attempt in (1, 2):
        proc = subprocess.run(cmd, cwd=wd, capture_output=True, text=True)
        text = (wd / "log.lammps").read_text() if (wd / "log.lammps").exists() else ""
        if proc.returncode == 0 and "ERROR" not in text:
            return text, wd
        err = re.search(r"^ERROR.*$", text + proc.stdout, re.M)
        err = err.group(0) if err else f"rc {proc.returncode}: {proc.stderr[-500:]}"
        if "exceeds tau/5" in err:
            raise Refused(err)
        print(f"  ({name} failed: {err}; retrying once)", flush=True)
        time.sleep(5)
    sys.exit(f"LAMMPS failed twice in {wd}: {err}")


def use_plugin_snapshot():
    """Runs every deck (and run_ssdem_bench's) with a copy of build/pkddemplugin.so taken now
    (benchlib.plugin_snapshot), so that one build measures everything even if build/ is rebuilt
    meanwhile. Returns the copy's path."""
    global LMP
    exe, env, _ = plugin_snapshot(ROOT, WORK / "plugin", PLUGIN)
    os.environ.update({k: env[k] for k in ("LD_LIBRARY_PATH", "LAMMPS_PLUGIN_PATH",
                                           "LAMMPS_POTENTIALS", "OMP_NUM_THREADS")})
    LMP = exe
    run_ssdem_bench.LMP = exe
    return WORK / "plugin" / PLUGIN


def one_sphere(surface, name, h, duration, every=1, **params):
    # every=None: the first and last steps only
    """One sphere on the pair style's fixed sphere (surface 'pair') or on a wall ('wall',
    params['wall'] the words after wall/pkd). Returns the trace columns and cost."""
    deck = PAIR_DECK if surface == "pair" else WALL_DECK
    steps = int(math.ceil(duration / h))
    params = dict(params, h=h, steps=steps, every=steps if every is None else every)
    text, wd = lammps(deck, name, params)
    a = np.loadtxt(wd / "trace.txt", comments="#", ndmin=2)
    m = float(re.search(r"^ACCURACY m (\S+)", text, re.M).group(1))
    cost = parse_cost(text)
    cost["cpu_per_s"] = cost["cpu"] / (steps * h)
    return {"t": a[:, 0], "th": a[:, 1], "x": a[:, 2:5], "v": a[:, 5:8], "w": a[:, 8:11],
            "f": a[:, 11:14], "nc": a[:, 14], "m": m, "cost": cost,
            "warnings": len(re.findall(r"^WARNING", text, re.M))}


# ---------------------------------------------------------------------------------------------
# the surfaces: where the sphere sits on each, its normal there, a tangent to slide or roll along

def s2(a):
    return math.sqrt(0.5) * a


# name: (wall words, point of the surface under the sphere, outward normal there (towards the
# sphere's centre), tangent, normal of the surface at a centre c (for the friction angle))
def flat(c):
    return np.array([0.0, 0.0, 1.0])


def cyl_in(c):     # axis x through the origin, sphere inside: the normal points to the axis
    p = np.array([0.0, c[1], c[2]])
    return -p / np.linalg.norm(p)


def cyl_out(c):
    p = np.array([0.0, c[1], c[2]])
    return p / np.linalg.norm(p)


def shell_in(c):   # centre at the origin, sphere inside
    return -np.asarray(c) / np.linalg.norm(c)


RC = 0.05          # cylinders' and shell's radius
WALLS = {
    "plane": ("plane origin 0 0 0 orient 0 0 1", (0, 0, 0), flat),
    "disk": ("disk origin 0 0 0 orient 0 0 1 radius 0.15", (0, 0, 0), flat),
    "rectangle": ("rectangle origin -0.15 -0.1 0 vertex1 0.3 0 0 vertex2 0 0.2 0", (0, 0, 0),
                  flat),
    "triangle": ("triangle origin -0.15 -0.1 0 vertex1 0.35 0 0 vertex2 0 0.3 0", (0, 0, 0),
                 flat),
    "cylinder-infinite, inside": (f"cylinder-infinite origin 0 0 0 orient 1 0 0 radius {RC}",
                                  (0, 0, -RC), cyl_in),
    "cylinder-finite, inside": (f"cylinder-finite origin 0 0 0 orient 1 0 0 radius {RC} "
                                "length 0.3", (0, 0, -RC), cyl_in),
    "cylinder-infinite, outside": (f"cylinder-infinite origin 0 0 0 orient 1 0 0 radius {RC}",
                                   (0, 0, RC), cyl_out),
    "shell, inside": (f"shell origin 0 0 0 orient 0 0 1 radius {RC} open-angle 90",
                      (0, 0, -RC), shell_in),
}
# rolling along x at constant normal needs a surface straight along x: not the shell
ROLL_WALLS = [w for w in WALLS if not w.startswith("shell")]


def surface_params(surface, wall, centre_height):
    """Placement of a sphere resting with its centre centre_height above the surface point."""
    if surface == "pair":
        return {"px": 0.0, "py": 0.0, "pz": RB + centre_height}
    words, point, _ = WALLS[wall]
    return {"wall": words, "px": point[0], "py": point[1], "pz": point[2] + centre_height}


def normal_at(surface, wall, c):
    if surface == "pair":
        return np.asarray(c) / np.linalg.norm(c)
    return WALLS[wall][2](c)


# ---------------------------------------------------------------------------------------------
# (a) restitution: walls (the pair style's is run_ssdem_bench.run_collisions)

V0 = 0.2
GAP = 0.1 * R


def wall_restitution(wall, en, n, phase=0.0):
    """phase: the start is moved back by phase h V0, so that the contact begins (and ends)
    at another point of a step."""
    m = mass()
    tau = contact_time(KN, en, m)
    h = tau / n
    gap = GAP + phase * h * V0
    p = surface_params("wall", wall, R + gap)
    p.update(vz=-V0, en=en, et=0.5, mus=0.0, integrator="nve/sphere")
    tr = one_sphere("wall", f"wall_e_{slug(wall)}_en{en:g}_n{n}_p{phase:.3f}", h,
                    gap / V0 + 2.0 * tau, every=None, **p)
    e = tr["v"][-1, 2] / V0
    return {"e": e, "err": abs(e - en) / en, "cost": tr["cost"]}


def slug(s):
    return re.sub(r"[^a-z0-9]+", "_", s.lower()).strip("_")


# ---------------------------------------------------------------------------------------------
# (b) oblique impact, sliding regime (pair style, on the flat fixed sphere)
#
# Walton (1993) / the hard-sphere limit: while the contact point slides throughout the impact,
# the tangential impulse is mus times the normal impulse, J_t = mus m (1 + en) vn; for a sphere
# with I = 2/5 m R^2 against an immovable surface the velocity changes by -J_t/m along the
# slide, the spin by J_t R / I, the contact point's slip by -(7/2) J_t/m, so the tangential
# restitution (hard_sphere.h's eps_t, u_t' = eps_t u_t, beta = 2/7) is
#     eps_t = 1 - (7/2) mus (1 + en) vn / vt.
# It slides throughout when eps_t > 0: vt/vn > (7/2) mus (1 + en) = 1.26 for mus 0.2, en 0.8.
OB_MUS, OB_EN, OB_VN, OB_VT = 0.2, 0.8, 0.2, 0.8


def oblique(n):
    m = mass()
    tau = contact_time(KN, OB_EN, m)
    h = tau / n
    t_hit = GAP / OB_VN
    p = surface_params("pair", None, R + GAP)
    p.update(px=-OB_VT * t_hit, vx=OB_VT, vz=-OB_VN, en=OB_EN, et=0.5, mus=OB_MUS,
             integrator="nve/sphere")
    tr = one_sphere("pair", f"pair_oblique_n{n}", h, t_hit + 2.0 * tau, every=None, **p)
    v, w = tr["v"][-1], tr["w"][-1]
    jn = v[2] + OB_VN                     # normal impulse / m
    jt = OB_VT - v[0]                     # tangential impulse / m
    jt_ref = OB_MUS * (1.0 + OB_EN) * OB_VN
    w_ref = jt_ref * R / (0.4 * R ** 2)
    ut = v[0] - R * w[1]                  # contact point's slip after, lever R (hard sphere)
    eps_ref = 1.0 - 3.5 * jt_ref / OB_VT
    return {"e_n": v[2] / OB_VN, "coulomb": jt / (OB_MUS * jn) - 1.0,
            "jt_err": jt / jt_ref - 1.0, "w_err": w[1] / w_ref - 1.0,
            "eps_t": ut / OB_VT, "eps_ref": eps_ref, "eps_err": ut / OB_VT - eps_ref,
            "lever": w[1] * 0.4 * R ** 2 / (jt * R) - 1.0, "cost": tr["cost"]}


# ---------------------------------------------------------------------------------------------
# (c) friction angle: a sphere that cannot roll (fix nve: its spin stays zero) rests at its
# static overlap; gravity turns slowly about the tangent at RATE rad/s from 0. It sticks while
# tan(angle between gravity and the surface's normal) < mus and slides above. The first slip
# is the first step where the contact force sits on the Coulomb limit, |F_t| = mus |F_N|; the
# angle (against the normal at the sphere's actual centre) where the contact force, which
# follows the load until then, reaches the limit is the measured friction angle. Its reference is atan(mus), exact for a quasi-static load: the lag of the spring behind
# a load turning at RATE is m RATE^2/kt = 1.5e-5 of the load, and the start-up transient decays
# as exp(-zeta_t w_t t) = exp(-112/s t) (1e-11 at the slip). The measurement's own resolution
# is one step's turn, RATE h (the "step" column): the slip happens within the last step before
# it, and the script checks that the measured angle lies in that step.
FA_MUS = 0.5
RATE = 2.0          # rad/s


def friction_angle(surface, wall, n):
    m = mass()
    tau = contact_time(KN, 0.5, m)
    h = tau / n
    x0 = m * G / KN
    p = surface_params(surface, wall, R - x0)
    p.update(en=0.5, et=0.5, mus=FA_MUS, integrator="nve", g=G, rate=RATE)
    theta_c = math.atan(FA_MUS)
    name = f"{surface}_angle_{slug(wall or 'sphere')}_n{n}"
    tr = one_sphere(surface, name, h, (theta_c + 0.15) / RATE, **p)
    c, f, th = tr["x"], tr["f"], tr["th"]
    ratio = np.empty(len(th))
    tan_g = np.empty(len(th))
    for i in range(len(th)):
        nh = normal_at(surface, wall, c[i])
        fn = f[i] @ nh
        ft = np.linalg.norm(f[i] - fn * nh)
        ratio[i] = ft / abs(fn) if fn != 0 else 0.0
        gvec = np.array([math.sin(th[i]), 0.0, 0.0]) - math.cos(th[i]) * flat(None)
        gn = gvec @ nh
        tan_g[i] = np.linalg.norm(gvec - gn * nh) / abs(gn)
    slip = np.nonzero(ratio >= FA_MUS * (1.0 - 1e-9))[0]
    if len(slip) == 0:
        raise RuntimeError(f"{name}: never slipped")
    i = slip[0]
    slid = np.linalg.norm(c[-1] - c[0])
    if slid < 10 * FA_MUS * m * G / KT:
        raise RuntimeError(f"{name}: slipped at step {i} but did not slide ({slid} m)")
    # Before the slip the contact force follows the load: ratio = q tan_g with q smooth (1 but
    # for the lag). The slip comes where the force reaches the limit, tan_g = mus/q: within the
    # last step before the first slip, which brackets it (lo, hi).
    q = ratio[i - 1] / tan_g[i - 1]
    tan_c = FA_MUS / q
    lo, hi = tan_g[i - 1] / FA_MUS - 1.0, tan_g[i] / FA_MUS - 1.0
    if not lo <= tan_c / FA_MUS - 1.0 <= hi:
        raise RuntimeError(f"{name}: the slip at {tan_c} is outside its step [{lo}, {hi}]")
    return {"tan": tan_c, "err": tan_c / FA_MUS - 1.0, "lo": lo, "hi": hi,
            "step": (tan_g[i] - tan_g[i - 1]) / FA_MUS, "cost": tr["cost"]}


# ---------------------------------------------------------------------------------------------
# (d) rolling deceleration: a sphere rolling without slip at V_ROLL (v = w l) on a level surface
# with mur decelerates, once the contact is older than tau, at
#     a = g mur (R_roll / l) / (1 + I / (m l^2)),  I = 2/5 m R^2,
# l the lever of the tangential force (wall: R - x0; pair: S12's l_n), R_roll rolling
# friction's arm (wall: R; pair: the reduced radius R RB/(R + RB)) (test_wall_physics.py).
# The fit runs from tau + 30 ms (the tangential spring's ringing below 1e-5) to the run's end.
RO_MUR, V_ROLL = 0.05, 0.3


def rolling(surface, wall, n):
    m = mass()
    tau = contact_time(KN, 0.5, m)
    h = tau / n
    x0 = m * G / KN
    if surface == "pair":
        rho = RB + R - x0
        lever = ((rho - RB) * (rho + RB) + R * R) / (2.0 * rho)    # l_n
        arm = R * RB / (R + RB)
    else:
        lever, arm = R - x0, R
    a_ref = G * RO_MUR * (arm / lever) / (1.0 + 0.4 * R ** 2 / lever ** 2)
    duration = 0.12
    p = surface_params(surface, wall, R - x0)
    vz = 0.0
    if surface == "pair":
        # The fixed sphere's top slopes by x/RB: gravity adds g x/RB along the path, linear in
        # time, which shifts a line fitted to v(t) by g x(t_mid)/RB, x at the fit window's mid
        # time. Start where the sphere passes the top (x = 0) at that time, on the surface,
        # moving along it.
        t_mid = 0.5 * (tau + 0.03 + duration)
        px = -(V_ROLL * t_mid - 0.5 * a_ref * t_mid ** 2)
        pz = math.sqrt((RB + R - x0) ** 2 - px ** 2)
        p.update(px=px, pz=pz)
        vz = -V_ROLL * px / pz
    else:
        p.update(px=p["px"] - 0.05)
    p.update(vx=V_ROLL, vz=vz, wy=V_ROLL / lever, en=0.5, et=0.5, mus=0.5,
             mur=RO_MUR, integrator="nve/sphere", g=G)
    tr = one_sphere(surface, f"{surface}_roll_{slug(wall or 'sphere')}_n{n}", h, duration,
                    every=max(1, n // 20), **p)
    t, vx = tr["t"], tr["v"][:, 0]
    sel = t >= tau + 0.03
    a = -np.polyfit(t[sel], vx[sel], 1)[0]
    return {"a": a, "a_ref": a_ref, "err": a / a_ref - 1.0, "cost": tr["cost"]}


# ---------------------------------------------------------------------------------------------
# (e) the heap

PILE_KN, PILE_EN = 4000.0, 0.5
PILE_DMIN = 0.009
PILE_SEED = 4821


def heap_angle(final):
    """Slope of the heap's surface: the top (z + r) of the beads in x bins one lattice spacing
    wide, fitted by a line between 80% and 20% of the highest bin's top; degrees."""
    a = np.loadtxt(final, skiprows=9)
    x, z, r = a[:, 1], a[:, 2], a[:, 3]
    width = 0.0105
    bins = np.floor(x / width).astype(int)
    xs, tops = [], []
    for b in range(bins.min(), bins.max() + 1):
        s = bins == b
        if s.any():
            xs.append((b + 0.5) * width)
            tops.append((z[s] + r[s]).max())
    xs, tops = np.array(xs), np.array(tops)
    hmax = tops.max()
    imax = int(np.argmax(tops))
    sel = (np.arange(len(xs)) > imax) & (tops <= 0.8 * hmax) & (tops >= 0.2 * hmax)
    slope = np.polyfit(xs[sel], tops[sel], 1)[0]
    return math.degrees(math.atan(-slope)), int(sel.sum())


def pile(n, seed):
    tau = contact_time(PILE_KN, PILE_EN, 0.5 * mass(0.5 * PILE_DMIN))
    h = tau / n
    text, wd = lammps(PILE_DECK, f"pile_n{n}_s{seed}",
                      variables={"h": f"{h:.17g}", "seed": seed, "kn": PILE_KN})
    angle, nbins = heap_angle(wd / "final.txt")
    cost = parse_cost(text)
    cost["cpu_per_s"] = cost["cpu"] / (cost["steps"] * h)
    ke = float(re.search(r"^ACCURACY ke (\S+)", text, re.M).group(1))
    return {"angle": angle, "bins": nbins, "ke": ke, "cost": cost,
            "us_atom_step": cost["loop"] / (cost["steps"] * cost["atoms"]) * 1e6}


# ---------------------------------------------------------------------------------------------

def attempt(what, fn, *args):
    try:
        return fn(*args)
    except Refused as exc:
        print(f"  {what}: refused: {exc}", flush=True)
        return {"refused": str(exc)}


def fmt(x, spec=".1e"):
    return "refused" if x is None else format(x, spec)


def build_info():
    """Which build of the contact loop ran (each log says so), from this run's logs."""
    for log in sorted(WORK.glob("*/log.lammps")):
        m = re.search(r"contact blocks run the (\S+) build", log.read_text())
        if m:
            return m.group(1)
    return None


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--divisions", type=int, nargs="+", default=[5, 10, 20, 50, 100, 200],
                    help="tau/h values")
    ap.add_argument("--pile-seeds", type=int, default=3,
                    help="beds (seeds of the positions and sizes) of the heap at each h")
    ap.add_argument("--phases", type=int, default=12,
                    help="points of a step at which the plane wall's head-on contact begins")
    ap.add_argument("--skip-walls", action="store_true")
    args = ap.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    RESULTS.mkdir(parents=True, exist_ok=True)
    start = time.time()
    divs = args.divisions
    res = {"divs": divs}
    snap = use_plugin_snapshot()
    res["plugin"] = (time.strftime("%Y-%m-%d %H:%M", time.gmtime(
        (ROOT / "build" / PLUGIN).stat().st_mtime)),
        subprocess.run(["md5sum", str(snap)], capture_output=True, text=True).stdout.split()[0])
    print(f"plugin: a copy of build/{PLUGIN} built {res['plugin'][0]} UTC, md5 "
          f"{res['plugin'][1]}", flush=True)

    print("(a) head-on restitution, two spheres (run_ssdem_bench.run_collisions)", flush=True)
    ns = types.SimpleNamespace(en=[0.5, 0.8], fractions=divs)
    res["collisions"] = run_ssdem_bench.run_collisions(ns)

    print("(b) oblique impact, sliding regime", flush=True)
    res["oblique"] = {n: attempt(f"oblique tau/{n}", oblique, n) for n in divs}
    print("(c) friction angle, (d) rolling deceleration: pair style", flush=True)
    res["angle_pair"] = {n: attempt(f"angle tau/{n}", friction_angle, "pair", None, n)
                         for n in divs}
    res["roll_pair"] = {n: attempt(f"roll tau/{n}", rolling, "pair", None, n) for n in divs}
    for n in divs:
        for key in ("oblique", "angle_pair", "roll_pair"):
            r = res[key][n]
            if "refused" not in r:
                print(f"  {key} tau/{n}: " + ", ".join(f"{k} {v:.3e}" for k, v in r.items()
                                                       if isinstance(v, float)), flush=True)

    print("(e) heap", flush=True)
    res["pile"] = {}
    for n in divs:
        runs = []
        for k in range(args.pile_seeds):
            r = attempt(f"pile tau/{n}", pile, n, PILE_SEED + 1000 * k)
            if "refused" in r:
                runs = r
                break
            runs.append(r)
            print(f"  tau/{n} seed {PILE_SEED + 1000 * k}: angle {r['angle']:.2f} deg over "
                  f"{r['bins']} bins, ke {r['ke']:.2e} J, {r['cost']['loop']:.1f} s", flush=True)
        res["pile"][n] = runs

    if not args.skip_walls:
        print(f"plane wall: restitution at {args.phases} points of a step where contact "
              f"begins", flush=True)
        res["phases"] = {}
        for en in (0.5, 0.8):
            for n in divs:
                errs = [attempt("phase", wall_restitution, "plane", en, n, k / args.phases)
                        for k in range(args.phases)]
                res["phases"][(en, n)] = [e["err"] for e in errs if "refused" not in e]
                if res["phases"][(en, n)]:
                    print(f"  en {en} tau/{n}: |e-en|/en median "
                          f"{np.median(res['phases'][(en, n)]):.2e} max "
                          f"{max(res['phases'][(en, n)]):.2e}", flush=True)
        print("walls: (a) restitution, (c) friction angle, (d) rolling", flush=True)
        res["walls"] = {}
        for wall in WALLS:
            entry = {"e0.5": {}, "e0.8": {}, "angle": {}, "roll": {}}
            for n in divs:
                entry["e0.5"][n] = attempt(f"{wall} e tau/{n}", wall_restitution, wall, 0.5, n)
                entry["e0.8"][n] = attempt(f"{wall} e tau/{n}", wall_restitution, wall, 0.8, n)
                entry["angle"][n] = attempt(f"{wall} angle tau/{n}", friction_angle, "wall",
                                            wall, n)
                if wall in ROLL_WALLS:
                    entry["roll"][n] = attempt(f"{wall} roll tau/{n}", rolling, "wall", wall, n)
            res["walls"][wall] = entry
            print(f"  {wall}: " + "; ".join(
                f"tau/{n} e {fmt(entry['e0.5'][n].get('err'))} angle "
                f"{fmt(entry['angle'][n].get('err'))} roll "
                f"{fmt(entry['roll'][n].get('err')) if n in entry['roll'] else 'n/a'}"
                for n in divs), flush=True)

    res["elapsed"] = time.time() - start
    res["build"] = build_info()
    write_markdown(res, RESULTS / "accuracy_ssdem.md")
    plots(res)
    print(f"wrote bench/results/accuracy_ssdem.md and its plots ({res['elapsed']:.0f} s in all)")


# ---------------------------------------------------------------------------------------------
# output

def get(d, key):
    return None if "refused" in d else d[key]


def pile_mean(runs):
    angles = [p["angle"] for p in runs]
    sem = np.std(angles, ddof=1) / math.sqrt(len(angles)) if len(angles) > 1 else float("nan")
    return float(np.mean(angles)), float(sem)


def write_markdown(res, path):
    divs = res["divs"]
    L = ["# Accuracy of pair_style ssdem and fix wall/pkd against h/tau and cost\n"]
    L.append(f"Generated by `bench/accuracy/run_ssdem_accuracy.py` on "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, {os.cpu_count()} cores "
             f"({cpu_name()}), {run_ssdem_bench.lammps_version()}, contact blocks: "
             f"{res['build'] or 'unknown'} build (PKDDEM_BATCH_BUILD="
             f"{os.environ.get('PKDDEM_BATCH_BUILD', 'unset')}), commit {git_commit_marked(ROOT)} (plugin built "
             f"{res['plugin'][0]} UTC, md5 {res['plugin'][1][:12]}); 1 rank, serial; "
             f"{res['elapsed']:.0f} s in all. `refused`: the run stopped with an ERROR (the "
             f"timestep guard refuses h > tau/5 for some type pair or wall).\n")
    L.append("Cost columns: `CPU s/s` is the run's LAMMPS Loop time x its % CPU use per "
             "simulated second (for the 1- and 2-sphere runs this is per-step overhead and "
             "trace output, a measure of steps, not of contact work); a contact lasts tau/h "
             "steps.\n")

    L.append("## (a) Head-on restitution, two equal spheres (pair style)\n")
    L.append("`run_ssdem_bench.run_collisions` (r = 1 cm, kn = 1e4 N/m, v0 = 0.2 m/s, "
             "`check no`), relative error |e - en|/en; the stock style with mapped gamma_n for "
             "comparison.\n")
    L.append("| h/tau | ssdem en 0.5 | ssdem en 0.8 | gran/hooke/history en 0.5 | "
             "gran/hooke/history en 0.8 | ssdem Loop s/s |")
    L.append("|---|---|---|---|---|---|")
    col = {(c["style"], c["en"], c["n"]): c for c in res["collisions"]}
    for n in divs:
        c = col.get(("ssdem", 0.5, n))
        cps = ""
        if c:
            m = mass()
            h = contact_time(1.0e4, 0.5, 0.5 * m) / n
            cps = f"{c['us_step'] * 1e-6 / h:.2g}"
        L.append(f"| 1/{n} | " + " | ".join(
            fmt(col[(s, e, n)]["err"], ".2e") if (s, e, n) in col else "-"
            for s, e in (("ssdem", 0.5), ("ssdem", 0.8), ("hooke_history", 0.5),
                         ("hooke_history", 0.8))) + f" | {cps} |")

    L.append("\n## (b) Oblique impact in the sliding regime (pair style)\n")
    L.append(f"A sphere (r = 1 cm, kn = 1e4 N/m, en = {OB_EN}, mus = {OB_MUS}, no spin) hits "
             f"the top of a fixed sphere of radius {RB:g} m (flat) at vn = {OB_VN} m/s, "
             f"vt = {OB_VT} m/s: vt/vn = {OB_VT / OB_VN:g} > (7/2) mus (1 + en) = "
             f"{3.5 * OB_MUS * (1 + OB_EN):.2f}, so it slides throughout. Hard-sphere "
             f"reference (Walton's sliding regime, hard_sphere.h's formulas at beta = 2/7): "
             f"J_t = mus J_n, dv_t = -mus (1 + en) vn, dw = (5/2) mus (1 + en) vn / R, "
             f"eps_t = 1 - (7/2) mus (1 + en) vn/vt = "
             f"{1 - 3.5 * OB_MUS * (1 + OB_EN) * OB_VN / OB_VT:.4f}. Columns: "
             f"J_t/(mus J_n) - 1 with the measured normal impulse; dv_t and dw against the "
             f"hard-sphere values with the nominal en; eps_t (contact point's slip after/before, "
             f"lever R) minus its reference; `lever`: dw I / (J_t R) - 1, the mean lever arm "
             f"of the soft contact (R - overlap) against R.\n")
    L.append("| h/tau | e_n | J_t/(mus J_n) - 1 | dv_t error | dw error | eps_t - ref | lever | "
             "CPU s/s |")
    L.append("|---|---|---|---|---|---|---|---|")
    for n in divs:
        o = res["oblique"][n]
        if "refused" in o:
            L.append(f"| 1/{n} | refused | | | | | | |")
            continue
        L.append(f"| 1/{n} | {o['e_n']:.6f} | {o['coulomb']:+.2e} | {o['jt_err']:+.2e} | "
                 f"{o['w_err']:+.2e} | {o['eps_err']:+.2e} | {o['lever']:+.2e} | "
                 f"{o['cost']['cpu_per_s']:.2f} |")

    L.append("\n## (c) Friction angle and (d) rolling deceleration (pair style)\n")
    L.append(f"(c): a sphere that cannot roll (fix nve, spin zero) on the fixed sphere's top, "
             f"mus = {FA_MUS}, gravity turning at {RATE} rad/s: tan(angle at the first slip)/mus "
             f"- 1, where the contact force that follows the load reaches the limit; `step`: "
             f"the last step before the first slip, in which it happens (tan(angle)/mus - 1 at "
             f"its ends). (d): a sphere "
             f"rolling at {V_ROLL} m/s with mur = {RO_MUR}, mus = 0.5: fitted deceleration "
             f"against g mur (R*/l)/(1 + I/(m l^2)).\n")
    L.append("| h/tau | (c) error | (c) step | (c) CPU s/s | (d) a (m/s^2) | (d) error | "
             "(d) CPU s/s |")
    L.append("|---|---|---|---|---|---|---|")
    for n in divs:
        c, d = res["angle_pair"][n], res["roll_pair"][n]
        cs = (f"{c['err']:+.2e} | {c['lo']:+.1e} .. {c['hi']:+.1e} | {c['cost']['cpu_per_s']:.2f}"
              if "refused" not in c else "refused | | ")
        ds = (f"{d['a']:.6f} | {d['err']:+.2e} | {d['cost']['cpu_per_s']:.2f}"
              if "refused" not in d else "refused | | ")
        L.append(f"| 1/{n} | {cs} | {ds} |")

    L.append("\n## (e) Heap slope of a collapsed column (pair style and plane walls)\n")
    L.append("`bench/accuracy/in.pile`: 600 beads (d 0.9-1.0 cm, kn 4000 N/m, en = et = 0.5, "
             "mus 0.5, mur 0.1), tau of the lightest pair; the slope of the heap's surface "
             "between 80% and 20% of its top. No analytic value: the reference is the value at "
             "the smallest h.\n")
    L.append("| h/tau | angle of each bed (deg) | mean | standard error | mean minus the "
             "smallest h's | KE at end (J) | us/atom-step | CPU s/s |")
    L.append("|---|---|---|---|---|---|---|---|")
    ok = [n for n in divs if isinstance(res["pile"][n], list) and res["pile"][n]]
    ref = pile_mean(res["pile"][max(ok)])[0] if ok else None
    for n in divs:
        runs = res["pile"][n]
        if n not in ok:
            L.append(f"| 1/{n} | refused | | | | | | |")
            continue
        mean, sem = pile_mean(runs)
        L.append(f"| 1/{n} | " + ", ".join(f"{p['angle']:.2f}" for p in runs) +
                 f" | {mean:.2f} | {sem:.2f} | {mean - ref:+.2f} | "
                 f"{max(p['ke'] for p in runs):.1e} | "
                 f"{np.mean([p['us_atom_step'] for p in runs]):.3f} | "
                 f"{np.mean([p['cost']['cpu_per_s'] for p in runs]):.1f} |")
    L.append("")

    if "walls" in res:
        L.append("\n## Walls (fix wall/pkd): (a) head-on restitution |e - en|/en\n")
        L.append("A sphere (r = 1 cm, kn = 1e4 N/m) at 0.2 m/s along the wall's normal, tau with "
                 "the sphere's mass.\n")
        walls = list(res["walls"])
        for en in ("0.5", "0.8"):
            L.append(f"\nen = {en}:\n")
            L.append("| wall | " + " | ".join(f"1/{n}" for n in divs) + " |")
            L.append("|---|" + "---|" * len(divs))
            for w in walls:
                L.append(f"| {w} | " + " | ".join(
                    fmt(get(res["walls"][w][f"e{en}"][n], "err"), ".2e") for n in divs) + " |")
        ph = res.get("phases", {})
        if ph:
            nph = max(len(v) for v in ph.values())
            L.append(f"\nThe plane's head-on contact begun at {nph} evenly spaced points of a "
                     f"step (the start moved back by k/{nph} h v0): |e - en|/en, median and "
                     f"largest of the {nph}:\n")
            L.append("| en | " + " | ".join(f"1/{n}" for n in divs) + " |")
            L.append("|---|" + "---|" * len(divs))
            for en in (0.5, 0.8):
                L.append(f"| {en} | " + " | ".join(
                    f"{np.median(ph[(en, n)]):.2e} / {max(ph[(en, n)]):.2e}"
                    if ph.get((en, n)) else "refused" for n in divs) + " |")
        L.append("\n## Walls: (c) friction angle, tan(angle at first slip)/mus - 1\n")
        L.append(f"As for the pair style (mus = {FA_MUS}, {RATE} rad/s); the angle against the "
                 "normal at the sphere's centre (cylinders: radial; shell: from its centre).\n")
        L.append("| wall | " + " | ".join(f"1/{n}" for n in divs) + " |")
        L.append("|---|" + "---|" * len(divs))
        for w in walls:
            L.append(f"| {w} | " + " | ".join(
                fmt(get(res["walls"][w]["angle"][n], "err"), "+.2e") for n in divs) + " |")
        L.append("\n## Walls: (d) rolling deceleration, a/a_ref - 1\n")
        L.append(f"mur = {RO_MUR}, 0.3 m/s along x (the cylinders' axis); "
                 "a_ref = g mur (R/l)/(1 + I/(m l^2)), l = R - x0.\n")
        L.append("| wall | " + " | ".join(f"1/{n}" for n in divs) + " |")
        L.append("|---|" + "---|" * len(divs))
        for w in walls:
            if res["walls"][w]["roll"]:
                L.append(f"| {w} | " + " | ".join(
                    fmt(get(res["walls"][w]["roll"][n], "err"), "+.2e") for n in divs) + " |")
        L.append("\nCPU s per simulated s of the plane's runs (the other walls' are alike): " +
                 ", ".join(f"1/{n}: " + "/".join(
                     fmt(get(res["walls"]["plane"][k][n], "cost") and
                         res["walls"]["plane"][k][n]["cost"]["cpu_per_s"], ".2f")
                     for k in ("e0.5", "angle", "roll")) for n in divs) +
                 " (restitution/angle/rolling).\n")
    L.append("\n![error against h/tau](accuracy_ssdem_error_vs_h.png)\n")
    L.append("![error against cost](accuracy_ssdem_error_vs_cost.png)\n")
    L.append("![walls](accuracy_walls.png)\n")
    path.write_text("\n".join(L) + "\n")


def series(res):
    """(label, [(n, error, cpu_per_s)]) of the pair style's measurements."""
    divs = res["divs"]
    m = mass()
    out = []
    for en in (0.5, 0.8):
        pts = []
        for c in res["collisions"]:
            if c["style"] == "ssdem" and c["en"] == en:
                h = contact_time(1.0e4, en, 0.5 * m) / c["n"]
                pts.append((c["n"], c["err"], c["us_step"] * 1e-6 / h))
        out.append((f"(a) restitution, en {en}", pts))

    def take(key, field, label, f=abs):
        pts = [(n, f(res[key][n][field]), res[key][n]["cost"]["cpu_per_s"]) for n in divs
               if "refused" not in res[key][n]]
        out.append((label, pts))
    take("oblique", "coulomb", "(b) J_t/(mus J_n) - 1")
    take("oblique", "eps_err", "(b) eps_t - ref")
    take("angle_pair", "err", "(c) friction angle")
    take("roll_pair", "err", "(d) rolling deceleration")
    ok = [n for n in divs if isinstance(res["pile"][n], list) and res["pile"][n]]
    if ok:
        ref = pile_mean(res["pile"][max(ok)])[0]
        pts = [(n, abs(pile_mean(res["pile"][n])[0] - ref) / ref,
                np.mean([p["cost"]["cpu_per_s"] for p in res["pile"][n]]))
               for n in ok if n != max(ok)]
        out.append(("(e) heap angle (mean of beds) vs smallest h", pts))
    return out


def plots(res):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = series(res)
    for kind, fname in (("h", "accuracy_ssdem_error_vs_h.png"),
                        ("cost", "accuracy_ssdem_error_vs_cost.png")):
        fig, ax = plt.subplots(figsize=(7.0, 4.8))
        for i, (label, pts) in enumerate(data):
            if not pts:
                continue
            pts = sorted(pts)
            xs = [1.0 / n if kind == "h" else c for n, _, c in pts]
            ys = [max(e, 1e-16) for _, e, _ in pts]
            ax.loglog(xs, ys, marker="os^vD<>p"[i % 8], label=label)
        ax.set_xlabel("h / tau" if kind == "h" else
                      "CPU seconds per simulated second (the measuring run)")
        ax.set_ylabel("relative error")
        ax.set_title("pair_style ssdem: error against " +
                     ("timestep" if kind == "h" else "cost"))
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(RESULTS / fname, dpi=110)
        plt.close(fig)
    if "walls" not in res:
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.4))
    for ax, key, title in zip(axes, ("e0.5", "angle", "roll"),
                              ("(a) restitution en 0.5", "(c) friction angle",
                               "(d) rolling deceleration")):
        for i, (w, entry) in enumerate(res["walls"].items()):
            pts = sorted((1.0 / n, max(abs(d["err"]), 1e-16)) for n, d in entry[key].items()
                         if "refused" not in d)
            if pts:
                xs, ys = zip(*pts)
                ax.loglog(xs, ys, marker="os^vD<>p"[i % 8], label=w)
        if key == "e0.5" and res.get("phases"):
            pts = sorted((1.0 / n, max(v)) for (en, n), v in res["phases"].items()
                         if en == 0.5 and v)
            if pts:
                xs, ys = zip(*pts)
                ax.loglog(xs, ys, "k--", marker="x",
                          label="plane, worst of the entry phases")
        ax.set_title(title)
        ax.set_xlabel("h / tau")
        ax.grid(True, which="both", lw=0.3)
    axes[0].set_ylabel("relative error")
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "accuracy_walls.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
