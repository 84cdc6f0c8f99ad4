"""Time per atom-step of pair_style ssdem in LIGGGHTS 3.8 (pkddem-liggghts) and in LAMMPS (the
plugin), side by side with LIGGGHTS's stock `pair_style gran model hooke/stiffness tangential
history` on the same dense bed: a periodic block of NX x NY x NZ slightly overlapping,
polydisperse mm spheres with random velocities and spins (no gravity, no walls: the ssdem wall
is not yet ported to LIGGGHTS), 1 MPI rank, the same contacts in every engine.

    .venv/bin/python bench/liggghts_bed/run_liggghts_bench.py [--n 20] [--steps 300]

Writes bench/results/liggghts_bed.md. The numbers are Loop time / (atoms x steps) of the timed
run after a warm-up run (ssdem's rolling and twisting terms then live).
"""

import argparse
import math
import os
import random
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "integration"))
import pkdtest  # noqa: E402
import test_liggghts as tl  # noqa: E402  (engines' environments, decks' heads, dump lines)

KN, EN, ET, MUS, MUR, MUT = 100.0, 0.8, 0.8, 0.5, 0.05, 0.05
KT = 2.0 / 7.0 * KN
RHO, D0 = 2500.0, 1.0e-3
DT = 5.0e-6


def bed_data(n, nz, seed=4928459):
    rng = random.Random(seed)
    a = 0.985 * D0
    atoms, vel = [], []
    k = 0
    for i in range(n):
        for j in range(n):
            for l in range(nz):
                k += 1
                d = D0 * rng.uniform(0.98, 1.0)
                x = [(c + 0.5) * a for c in (i, j, l)]
                atoms.append(f"{k} 1 {d!r} {RHO!r} {x[0]!r} {x[1]!r} {x[2]!r}")
                vel.append(f"{k} " + " ".join(repr(rng.uniform(-0.01, 0.01)) for _ in range(3)) +
                           " " + " ".join(repr(rng.uniform(-5.0, 5.0)) for _ in range(3)))
    return (f"bench bed\n\n{k} atoms\n1 atom types\n\n0 {n * a!r} xlo xhi\n0 {n * a!r} ylo yhi\n"
            f"0 {nz * a!r} zlo zhi\n\nAtoms\n\n" + "\n".join(atoms) + "\n\nVelocities\n\n" +
            "\n".join(vel) + "\n"), k


def pair_lines(style):
    meff = 0.5 * math.pi / 6.0 * RHO * (0.99 * D0) ** 3
    cn = 2.0 * pkdtest.damping_ratio(EN) * math.sqrt(KN * meff)
    ct = 2.0 * pkdtest.damping_ratio(ET) * math.sqrt(KT * meff)
    if style == "ssdem_plain":
        return f"pair_style ssdem\npair_coeff * * kn {KN!r} kt {KT!r} en {EN!r} et {ET!r} mus {MUS!r}\n"
    if style == "ssdem_full":
        return (f"pair_style ssdem\npair_coeff * * kn {KN!r} kt {KT!r} en {EN!r} et {ET!r} "
                f"mus {MUS!r} mur {MUR!r} mut {MUT!r}\n")
    if style in ("stock_hooke", "stock_hooke_cdt"):
        extra = " rolling_friction cdt" if style == "stock_hooke_cdt" else ""
        lines = (f"fix m1 all property/global kn peratomtypepair 1 {KN!r}\n"
                 f"fix m2 all property/global kt peratomtypepair 1 {KT!r}\n"
                 f"fix m3 all property/global gamman_abs peratomtypepair 1 {cn!r}\n"
                 f"fix m4 all property/global gammat_abs peratomtypepair 1 {ct!r}\n"
                 f"fix m5 all property/global coefficientFriction peratomtypepair 1 {MUS!r}\n")
        if extra:
            lines += f"fix m6 all property/global coefficientRollingFriction peratomtypepair 1 {MUR!r}\n"
        return (lines + "pair_style gran model hooke/stiffness tangential history"
                f"{extra} absolute_damping on\npair_coeff * *\n")
    raise ValueError(style)


def deck(engine, style, warmup, steps):
    return (tl.head(engine) + "read_data bed.data\n" + pair_lines(style) +
            f"timestep {DT!r}\nneighbor 1.0e-4 bin\nneigh_modify delay 0 every 1 check yes\n"
            f"fix 1 all nve/sphere\nthermo {steps}\nrun {warmup}\nrun {steps}\n")


LOOP = re.compile(r"Loop time of (\S+) on \d+ procs for (\d+) steps with (\d+) atoms")


def timed(workdir, log):
    text = (workdir / log).read_text()
    t, steps, natoms = [(float(a), int(b), int(c)) for a, b, c in LOOP.findall(text)][-1]
    return 1e6 * t / (steps * natoms)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=20)
    ap.add_argument("--nz", type=int, default=10)
    ap.add_argument("--warmup", type=int, default=100)
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    data, natoms = bed_data(args.n, args.nz)
    files = {"bed.data": data}
    rows = []
    for engine, style in (("liggghts", "stock_hooke"), ("liggghts", "stock_hooke_cdt"),
                          ("liggghts", "ssdem_plain"), ("liggghts", "ssdem_full"),
                          ("lammps", "ssdem_plain"), ("lammps", "ssdem_full")):
        text = deck(engine, style, args.warmup, args.steps)
        name = f"bench_{style}"
        if engine == "liggghts":
            wd = tl.run_liggghts(text, name, files=files)
            us = timed(wd, "log.liggghts")
        else:
            wd = pkdtest.run(text, f"liggghts_{name}", files=files).workdir
            us = timed(wd, "log.lammps")
        rows.append((engine, style, us))
        print(f"{engine:9s} {style:16s} {us:.3f} us/atom-step", flush=True)
    out = ROOT / "bench" / "results" / "liggghts_bed.md"
    lines = [f"# Dense bed, {natoms} atoms, 1 rank, {args.steps} timed steps "
             "(bench/liggghts_bed/run_liggghts_bench.py)", "",
             "| engine | pair style | us per atom-step |", "| --- | --- | --- |"]
    names = {"stock_hooke": "gran model hooke/stiffness tangential history",
             "stock_hooke_cdt": "... + rolling_friction cdt",
             "ssdem_plain": "ssdem (en, et, mus)", "ssdem_full": "ssdem (+ mur, mut)"}
    lines += [f"| {e} | {names[s]} | {us:.3f} |" for e, s, us in rows]
    lines += ["", "One run each, on whatever machine ran the script (a shared 2-core one gives "
              "differences of tens of % between repeats): compare within a table, not across."]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
