#!/usr/bin/env python3
"""pkddem benchmark: fix hsdem (event-driven hard spheres) against REBOUND and pair_style ssdem.

a. Collisions per second on the same elastic granular gas (8000 spheres of diameter 1, packing
   fraction 0.1, periodic box, Maxwellian velocities, smooth: no spins), fix hsdem against
   REBOUND 5 (leapfrog, collision "linetree", collision_resolve "hardsphere", one periodic root
   box with ghost boxes), from one state (bench/hsdem/in.gas_ic relaxes a lattice with a few
   elastic hsdem steps and writes it; both read it), over the same simulated time.
b. Free cooling (en = 0.9, smooth) of a dilute gas (1728 spheres, packing 0.128) with fix hsdem
   and with pair_style ssdem + fix nve/sphere at h = tau/20, tau/50, tau/100, from one state:
   T(t) against Haff's law T0 / (1 + t/t0)^2, t0 = 6 / ((1 - en^2) omega0).

Writes bench/results/hsdem.md and bench/results/hsdem_haff.png; LAMMPS logs and data go to
bench/results/hsdem_*.log / *.data (git-ignored). This is a benchmark: it asserts nothing.

Usage: .venv/bin/python bench/hsdem/run_hsdem_bench.py        (about 5 minutes on 2 shared cores)
"""

import argparse
import datetime
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchlib import cpu_name, git_commit_marked, log_runs  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
DECKS = ROOT / "bench" / "hsdem"
RESULTS = ROOT / "bench" / "results"
LMP = ROOT / "bin" / "lmp"

# a. elastic gas: 20^3 spheres, packing 0.1
A_CELLS, A_PHI = 20, 0.1
A_TEND = 2.0
A_TIMES = [0.2, 0.5, 1.0, 1.5, 2.0]     # multiples of 0.1 (thermo interval)
A_HS_DT = [0.05, 0.02]             # fix hsdem steps; skin 1.0, |v| max ~ 5 -> < 0.25 per step
A_RB_DT = [1e-3, 5e-4]             # REBOUND steps
# b. cooling gas: 12^3 spheres, lattice spacing 1.6 (packing 0.128), en 0.9
B_CELLS, B_SPACING, B_EN = 12, 1.6, 0.9
B_TEND = 20.0                      # about 1.5 t0
B_HS_DT = 0.05
B_DIVS = [20, 50, 100]             # ssdem h = tau / div
B_VMAX, B_DELTA = 5.0, 0.01        # kn = m_eff (v_max / delta)^2, m_eff = 1/2
B_KN = 0.5 * (B_VMAX / B_DELTA) ** 2


def lammps(deck, log, variables):
    cmd = [str(LMP), "-in", str(DECKS / deck), "-log", str(log), "-screen", "none", "-nocite"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    t = time.perf_counter()
    p = subprocess.run(cmd, cwd=RESULTS, capture_output=True, text=True)
    wall = time.perf_counter() - t
    text = Path(log).read_text() if Path(log).exists() else ""
    if p.returncode != 0:
        err = [l for l in (text + p.stdout + p.stderr).splitlines() if "ERROR" in l]
        sys.exit(f"LAMMPS failed ({p.returncode}): {' '.join(cmd)}\n" +
                 ("\n".join(err) or (text + p.stderr)[-2000:]))
    return text, wall


def loop_time(text):
    return log_runs(text)[-1]["loop"]


def thermo_rows(text, ncol):
    rows = []
    for line in text.splitlines():
        p = line.split()
        if len(p) == ncol and p[0].isdigit():
            try:
                rows.append([float(q) for q in p])
            except ValueError:
                pass
    return np.array(rows)


def read_data(path):
    """Positions and velocities (sorted by atom ID) and the box length of a write_data file."""
    lines = Path(path).read_text().splitlines()
    L = None
    sec, atoms, vels = None, {}, {}
    for line in lines:
        p = line.split()
        if len(p) == 4 and p[2:] == ["xlo", "xhi"]:
            L = float(p[1]) - float(p[0])
            lo = float(p[0])
        if line.startswith("Atoms"):
            sec = "a"
            continue
        if line.startswith("Velocities"):
            sec = "v"
            continue
        if not p or not p[0].isdigit():
            continue
        if sec == "a":
            atoms[int(p[0])] = [float(q) for q in p[4:7]]
        elif sec == "v":
            vels[int(p[0])] = [float(q) for q in p[1:4]]
    ids = sorted(atoms)
    x = np.array([atoms[i] for i in ids]) - lo
    v = np.array([vels[i] for i in ids])
    return x, v, L


# ----------------------------------------------------------------------------------------------
# a. collisions per second


def rebound_run(x, v, L, dt, times):
    import rebound
    sim = rebound.Simulation()
    sim.integrator = "leapfrog"
    sim.gravity = "none"
    sim.collision = "linetree"
    sim.collision_resolve = "hardsphere"        # coefficient_of_restitution unset: elastic
    sim.boundary = "periodic"
    sim.root_size = L
    sim.N_root_x = sim.N_root_y = sim.N_root_z = 1
    sim.N_ghost_x = sim.N_ghost_y = sim.N_ghost_z = 1
    for xi, vi in zip(x, v):                    # REBOUND's box is centred on the origin
        sim.add(m=1.0, r=0.5, x=xi[0] - L / 2, y=xi[1] - L / 2, z=xi[2] - L / 2,
                vx=vi[0], vy=vi[1], vz=vi[2])
    sim.dt = dt

    def ke():
        return sum(0.5 * p.m * (p.vx ** 2 + p.vy ** 2 + p.vz ** 2) for p in sim.particles)

    ke0, out, wall = ke(), [], 0.0
    for t in times:
        t1 = time.perf_counter()
        sim.integrate(t, exact_finish_time=1)
        wall += time.perf_counter() - t1
        out.append((sim.collisions_log_n, ke()))
    return dict(counts=[c for c, _ in out], ke=[k for _, k in out], ke0=ke0, wall=wall,
                collisions=out[-1][0], steps=int(round(times[-1] / dt)))


def part_a(report):
    data = RESULTS / "hsdem_gas8000.data"
    s = (math.pi / 6 / A_PHI) ** (1 / 3)
    lammps("in.gas_ic", RESULTS / "hsdem_gas8000_ic.log",
           dict(n=A_CELLS, s=repr(s), seed=8841, steps=200, out=data.name))
    x, v, L = read_data(data)
    print(f"a. {len(x)} spheres, box {L:.4f}, packing {len(x) * math.pi / 6 / L ** 3:.4f}",
          flush=True)
    hs = []
    for dt in A_HS_DT:
        every = int(round(0.1 / dt))
        text, wall = lammps("in.gas_hsdem", RESULTS / f"hsdem_a_hsdem_dt{dt}.log",
                            dict(data=data.name, en=1.0, dt=dt, skin=1.0, tend=A_TEND,
                                 every=every))
        rows = thermo_rows(text, 4)
        counts = [int(rows[np.argmin(abs(rows[:, 1] - t)), 3]) for t in A_TIMES]
        ke = rows[:, 2]
        hs.append(dict(dt=dt, loop=loop_time(text), wall=wall, collisions=counts[-1],
                       counts=counts, drift=abs(ke - ke[0]).max() / ke[0],
                       steps=int(round(A_TEND / dt))))
        print(f"   hsdem dt {dt}: {counts[-1]} collisions in {hs[-1]['loop']:.3g} s", flush=True)
    rb = []
    for dt in A_RB_DT:
        r = rebound_run(x, v, L, dt, A_TIMES)
        r["dt"] = dt
        r["drift"] = abs(np.array(r["ke"]) - r["ke0"]).max() / r["ke0"]
        rb.append(r)
        print(f"   REBOUND dt {dt}: {r['collisions']} collisions in {r['wall']:.3g} s", flush=True)

    ref = hs[0]
    rate = lambda c, w: c / w
    lines = ["## a. Collisions per second: fix hsdem against REBOUND (elastic gas)", "",
             f"{len(x)} spheres of diameter 1 and mass 1 in a periodic cube of side {L:.4f} "
             f"(packing fraction {A_PHI}), Maxwellian velocities at T = 1 relaxed by 200 elastic "
             f"hsdem steps of 0.02 from a simple cubic lattice (`bench/hsdem/in.gas_ic`); both "
             f"codes start from that one data file and run t = {A_TEND} (about "
             f"{2 * ref['collisions'] / len(x):.1f} collisions per sphere). en = 1, smooth (fix "
             "hsdem et 1; REBOUND has no spins). fix hsdem: skin 1.0 "
             "(`bench/hsdem/in.gas_hsdem`). REBOUND 5: leapfrog, `collision linetree` (its tree "
             "version of `line`; plain `line` is O(N^2) over 27 ghost boxes: ~130x slower than `linetree` already for 1000 spheres), "
             "`collision_resolve hardsphere`, one periodic root box with one ghost box each way; "
             "the time is `sim.integrate` alone. One core each.", "",
             "| code | step | steps | collisions | wall time (s) | collisions / s | "
             "KE drift (rel.) | vs hsdem speed |", "|---|---|---|---|---|---|---|---|"]
    for h in hs:
        lines.append(f"| fix hsdem | {h['dt']} | {h['steps']} | {h['collisions']} | "
                     f"{h['loop']:.3g} | {rate(h['collisions'], h['loop']):.3g} | "
                     f"{h['drift']:.1g} | {rate(h['collisions'], h['loop']) / rate(ref['collisions'], ref['loop']):.3g} |")
    for r in rb:
        lines.append(f"| REBOUND | {r['dt']} | {r['steps']} | {r['collisions']} | "
                     f"{r['wall']:.3g} | {rate(r['collisions'], r['wall']):.3g} | "
                     f"{r['drift']:.1g} | {rate(r['collisions'], r['wall']) / rate(ref['collisions'], ref['loop']):.3g} |")
    ratio = rate(ref["collisions"], ref["loop"]) / rate(rb[-1]["collisions"], rb[-1]["wall"])
    ratio1 = rate(ref["collisions"], ref["loop"]) / rate(rb[0]["collisions"], rb[0]["wall"])
    lines += ["", f"**fix hsdem (step {ref['dt']}) makes {ratio1:.3g}x as many collisions per "
              f"second as REBOUND at dt = {rb[0]['dt']}, {ratio:.3g}x at dt = {rb[-1]['dt']}.** "
              "fix hsdem's loop time is LAMMPS's `Loop time` (the whole step: drift, events, "
              "neighbour lists, output).", "",
              "Accuracy. fix hsdem's collisions do not depend on its step (the table's two steps "
              "make the same collisions, below); REBOUND's line detection resolves each collision "
              "at the end-of-step positions, an O(dt) error per collision. Kinetic energy is no "
              "test at en = 1 (both conserve it per collision, to round-off). Cumulative "
              "collision counts at the same times (identical until chaos separates the "
              "trajectories, after that equal only statistically):", "",
              "| t | " + " | ".join(f"hsdem {h['dt']}" for h in hs) + " | " +
              " | ".join(f"REBOUND {r['dt']}" for r in rb) + " |",
              "|---|" + "---|" * (len(hs) + len(rb))]
    for k, t in enumerate(A_TIMES):
        lines.append(f"| {t} | " + " | ".join(str(h["counts"][k]) for h in hs) + " | " +
                     " | ".join(f"{r['counts'][k]} ({r['counts'][k] - ref['counts'][k]:+d})"
                                for r in rb) + " |")
    report += lines + [""]
    return dict(ratio=ratio, ratio1=ratio1)


# ----------------------------------------------------------------------------------------------
# b. Haff's law


def haff_fit(t, T, ncoll, n_atoms, en, block):
    """omega (collisions per particle per time) over blocks against sqrt(T): omega0, t0, and the
    largest deviation of T from T0 / (1 + t / t0)^2 (test_haff_law's method)."""
    b = slice(None, None, block)
    tb, kb, nb = t[b], T[b], ncoll[b]
    omega = 2.0 * np.diff(nb) / (n_atoms * np.diff(tb))
    ratio = omega / np.sqrt(0.5 * (kb[1:] + kb[:-1]) / T[0])
    omega0 = ratio.mean()
    t0 = 6.0 / ((1 - en ** 2) * omega0)
    return omega0, t0, ratio.std() / ratio.mean()


def haff_dev(t, T, t0):
    return np.abs(T / (T[0] / (1 + t / t0) ** 2) - 1).max()


def part_b(report, make_plot=True):
    data = RESULTS / "hsdem_gas1728.data"
    lammps("in.gas_ic", RESULTS / "hsdem_gas1728_ic.log",
           dict(n=B_CELLS, s=B_SPACING, seed=8841, steps=300, out=data.name))
    n_atoms = B_CELLS ** 3
    every_t = 0.2
    runs = []
    # fix hsdem
    every = int(round(every_t / B_HS_DT))
    text, wall = lammps("in.gas_hsdem", RESULTS / "hsdem_b_hsdem.log",
                        dict(data=data.name, en=B_EN, dt=B_HS_DT, skin=1.0, tend=B_TEND,
                             every=every))
    rows = thermo_rows(text, 4)
    t, T, nc = rows[:, 1], rows[:, 2], rows[:, 3]
    omega0, t0, spread = haff_fit(t, T, nc, n_atoms, B_EN, 5)
    runs.append(dict(name="fix hsdem", step=f"{B_HS_DT}", steps=len(t) - 1 and
                     int(round(B_TEND / B_HS_DT)), loop=loop_time(text), t=t, T=T,
                     coll=nc[-1], omega0=omega0, t0=t0, spread=spread, overlap=None))
    hs_t0, hs_t, hs_T = t0, t, T
    print(f"b. hsdem: t0 {t0:.4g}, {int(nc[-1])} collisions, {runs[0]['loop']:.3g} s", flush=True)
    zeta = -math.log(B_EN) / math.sqrt(math.pi ** 2 + math.log(B_EN) ** 2)
    tau = math.pi * math.sqrt(0.5 / B_KN) / math.sqrt(1 - zeta ** 2)
    for div in B_DIVS:
        sample = max(1, div // 5)                   # every tau/5
        h = tau / div
        every = int(round(every_t / h))
        series = RESULTS / f"hsdem_b_ssdem_div{div}_series.log"
        text, wall = lammps("in.gas_ssdem", RESULTS / f"hsdem_b_ssdem_div{div}.log",
                            dict(data=data.name, kn=repr(B_KN), en=B_EN, div=div, tend=B_TEND,
                                 sample=sample, every=every, series=series.name))
        rows = thermo_rows(text, 3)
        t, T = rows[:, 1], rows[:, 2]
        s = np.loadtxt(series, comments="#")
        st, contacts, dmin = s[:, 0] * h, s[:, 1], s[:, 2]
        # a linear spring-dashpot contact lasts tau whatever its speed: collisions so far are
        # the time integral of the number of contacts over tau
        ncoll_s = np.concatenate([[0.0], np.cumsum(contacts) * sample * h / tau])
        ncoll = np.interp(t, np.concatenate([[0.0], st]), ncoll_s)
        omega0, t0, spread = haff_fit(t, T, ncoll, n_atoms, B_EN, 5)
        ov = (1.0 - dmin[dmin < 1.0].min()) / 0.5 if (dmin < 1.0).any() else 0.0
        warned = [float(m) for m in re.findall(r"overlap by (\S+) of the smaller", text)]
        runs.append(dict(name="ssdem + nve/sphere", step=f"tau/{div} = {h:.3g}",
                         steps=int(round(B_TEND / h)), loop=loop_time(text), t=t, T=T,
                         coll=ncoll[-1], omega0=omega0, t0=t0, spread=spread, overlap=ov,
                         warned=max(warned) if warned else None, div=div))
        print(f"   ssdem tau/{div}: t0 {t0:.4g}, {ncoll[-1]:.0f} collisions, max overlap "
              f"{ov:.3g} R, {runs[-1]['loop']:.3g} s", flush=True)

    lines = ["## b. Free cooling: fix hsdem against pair_style ssdem (Haff's law)", "",
             f"{n_atoms} spheres of diameter 1 and mass 1 in a periodic cube of side "
             f"{B_CELLS * B_SPACING:.4g} (packing fraction {n_atoms * math.pi / 6 / (B_CELLS * B_SPACING) ** 3:.3f}), "
             "T = 1 relaxed by 300 elastic hsdem steps of 0.02 from a lattice; all runs start "
             f"from that one data file and cool freely for t = {B_TEND} with en = {B_EN}, smooth "
             "spheres (fix hsdem et 1; ssdem mus 0, so no tangential force and no spins). "
             f"ssdem: kn = m_eff (v_max / delta)^2 = 0.5 ({B_VMAX} / {B_DELTA})^2 = {B_KN:.4g} "
             f"(v_max = {B_VMAX} the largest normal impact speeds at T0 = 1, delta = {B_DELTA} = "
             f"2% of the radius), contact time tau = {tau:.4g}; `fix nve/sphere`, neighbor skin "
             "0.3 (`bench/hsdem/in.gas_ssdem`). Collisions of ssdem: the number of contacts, "
             "sampled every tau/5 (compute contact/atom), integrated over time and divided by "
             "tau (a linear spring-dashpot contact lasts tau at any speed). Max overlap: the "
             "closest pair at those samples (compute pair/local dist; a contact's peak is within "
             "5% of the sampled maximum), as a fraction of the radius; the sampling and its "
             "computes are in ssdem's run time (about 8%).", "",
             "Haff: T(t) = T0 / (1 + t/t0)^2, t0 = 6 / ((1 - en^2) omega0), omega0 the "
             "collision rate per particle over blocks of t = 1, divided by sqrt(T/T0), averaged "
             "(spread: the relative standard deviation of that ratio over the blocks). "
             "'dev own' uses the run's own t0, 'dev hsdem t0' hsdem's t0, 'dev hsdem T(t)' is "
             "the largest |T/T_hsdem - 1| (chaos makes the runs' histories differ by their "
             "noise, ~2% for 1728 spheres).", "",
             "| model | step | steps | run time (s) | collisions | omega0 | t0 | spread | "
             "dev own | dev hsdem t0 | dev hsdem T(t) | max overlap / R |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        Ths = np.interp(r["t"], hs_t, hs_T)
        r["dev_own"] = haff_dev(r["t"], r["T"], r["t0"])
        r["dev_hs"] = haff_dev(r["t"], r["T"], hs_t0)
        r["dev_T"] = np.abs(r["T"] / Ths - 1).max()
        ov = "—" if r["overlap"] is None else f"{r['overlap']:.3g}"
        lines.append(f"| {r['name']} | {r['step']} | {r['steps']} | {r['loop']:.3g} | "
                     f"{r['coll']:.0f} | {r['omega0']:.4g} | {r['t0']:.4g} | "
                     f"{r['spread']:.2g} | {r['dev_own']:.2g} | {r['dev_hs']:.2g} | "
                     f"{r['dev_T']:.2g} | {ov} |")
    speed = [r["loop"] / runs[0]["loop"] for r in runs[1:]]
    lines += ["", f"The run reaches t = {B_TEND / hs_t0:.2g} t0 (hsdem's t0); T falls to "
              f"{hs_T[-1] / hs_T[0]:.3g} T0. ssdem takes " +
              ", ".join(f"{x:.0f}x" for x in speed) + " fix hsdem's time at tau/" +
              ", tau/".join(str(d) for d in B_DIVS) + ". ssdem's overlap warnings (every step, "
              "at 25% steps) peaked at " +
              ", ".join("—" if r.get("warned") is None else f"{r['warned']:.3g}"
                        for r in runs[1:]) + " of the radius.", ""]
    report += lines
    if make_plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
        tt = np.linspace(0, B_TEND, 200)
        ax.plot(tt / hs_t0, 1 / (1 + tt / hs_t0) ** 2, "k-", lw=2.5, alpha=0.35,
                label="Haff, hsdem's $t_0$")
        styles = ["-", "--", "-.", ":"]
        for r, ls in zip(runs, styles):
            ax.plot(r["t"] / hs_t0, r["T"] / r["T"][0], ls, lw=1.3,
                    label=f"{r['name']}, {r['step'].split(' =')[0]}")
            bx.plot(r["t"] / hs_t0, r["T"] / (r["T"][0] / (1 + r["t"] / hs_t0) ** 2) - 1, ls,
                    lw=1.0, label=f"{r['name']}, {r['step'].split(' =')[0]}")
        ax.set_xlabel("$t / t_0$")
        ax.set_ylabel("$T / T_0$")
        ax.set_title(f"Free cooling, {n_atoms} spheres, $e_n$ = {B_EN}")
        ax.legend(fontsize=8)
        bx.axhline(0, color="k", lw=0.5)
        bx.set_xlabel("$t / t_0$")
        bx.set_ylabel("$T / T_{Haff} - 1$")
        bx.set_title("Deviation from Haff's law (hsdem's $t_0$)")
        bx.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(RESULTS / "hsdem_haff.png", dpi=120)
    return runs




def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skip-a", action="store_true", help="skip the REBOUND comparison")
    ap.add_argument("--skip-b", action="store_true", help="skip the Haff's law comparison")
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    RESULTS.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    load0 = os.getloadavg()
    report = []
    if not args.skip_a:
        part_a(report)
    if not args.skip_b:
        part_b(report)
    elapsed = time.perf_counter() - t_start
    load1 = os.getloadavg()
    import rebound
    head = ["# Benchmark: fix hsdem against REBOUND and pair_style ssdem", "",
            "Measured by `bench/hsdem/run_hsdem_bench.py` (a benchmark: it asserts nothing).", "",
            "```", ".venv/bin/python bench/hsdem/run_hsdem_bench.py" +
            (" --skip-a" if args.skip_a else "") + (" --skip-b" if args.skip_b else ""), "```",
            "",
            f"* date: {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}, commit "
            f"{git_commit_marked(ROOT)}",
            f"* CPU: {cpu_name()}, {os.cpu_count()} cores; every run on 1 core (1 MPI rank, "
            "OMP_NUM_THREADS=1)",
            f"* load average at start / end: {load0[0]:.2f} / {load1[0]:.2f}"
            + (" — **the machine was shared with other jobs** (2 cores, load > 2): "
               "times are indicative only; the same work can take up to 2x longer from one "
               "run to the next (compare REBOUND's two steps, which differ 2x in work)" if max(load0[0], load1[0]) > 1.2
               else ""),
            f"* LAMMPS {'22Jul2025'} with the pkddem plugin (`bin/lmp`), REBOUND "
            f"{rebound.__version__}, numpy {np.__version__}",
            f"* whole benchmark: {elapsed:.0f} s", ""]
    text = "\n".join(head + report) + "\n"
    (RESULTS / "hsdem.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
