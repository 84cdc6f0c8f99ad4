#!/usr/bin/env python3
"""The flight-like shot of examples/sampler: a 5 g tantalum sphere at 300 m/s into a bed under a
sampler horn in 1e-5 g, with soft spheres (pair_style ssdem, the reference) and hard spheres
(fix hsdem at two timesteps). Writes horn_results.md (mass in the horn, projectile speed,
momentum balance, largest overlap, run time, and the hard-sphere runs' difference from the
soft-sphere one) and horn.png (mass entering the horn against time).

    ../../.venv/bin/python run_horn.py                  # reduced: 3 cm horn, 1 ms (a few minutes)
    ../../.venv/bin/python run_horn.py --no-run
    ../../.venv/bin/python run_horn.py --var Rh 0.10 --var Rc 0.12 --var Hc 0.08 --var tend 0.003   # flight size
"""

import argparse
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_sweeps  # noqa: E402  (its lmp() and env())

HERE = run_sweeps.HERE


def read(path):
    lines = path.read_text().splitlines()
    meta = dict(zip(*[iter(lines[0].split(":", 1)[1].split())] * 2))
    rows = [list(map(float, ln.split())) for ln in lines if ln and not ln.startswith("#")]
    return meta, rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--workdir", type=Path, default=HERE)
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"))
    args = ap.parse_args()
    work = args.workdir.resolve()
    work.mkdir(parents=True, exist_ok=True)
    v = dict(Rc=0.04, Hc=0.05, Rh=0.03, tend=0.001)
    v.update({k: val for k, val in args.var})
    bed = {k: v[k] for k in ("Rc", "Hc")}
    runs = [("ssdem", {}), ("hsdem", dict(hdt=1e-7)), ("hsdem", dict(hdt=4e-7))]
    tags = [f"{m}{'' if not o else '.dt' + str(o['hdt'])}" for m, o in runs]
    walls = {}
    if not args.no_run:
        name = f"target.d0.005.R{bed['Rc']}.H{bed['Hc']}.s4821.v300.restart"
        if not (work / name).exists():
            _, w = run_sweeps.lmp("in.target", work, dict(v=300, **bed), "log.target.horn")
            print(f"target: {w:.0f} s", flush=True)
        for (model, opt), tag in zip(runs, tags):
            _, w = run_sweeps.lmp("in.horn", work, dict(model=model, tag=tag, **v, **opt),
                                  f"log.horn.{tag}")
            walls[tag] = w
            (work / f"wall.horn.{tag}").write_text(f"{w:.1f}\n")
            print(f"horn {tag}: {w:.0f} s", flush=True)
    res = {}
    for tag in tags:
        p = work / f"horn.{tag}.dat"
        if p.exists():
            meta, rows = read(p)
            wf = work / f"wall.horn.{tag}"
            ov = work / f"overlap.horn.{tag}.dat"
            omax = (max(float(ln.split()[1]) for ln in ov.read_text().splitlines()
                        if ln and not ln.startswith("#")) if ov.exists() else float("nan"))
            res[tag] = dict(meta=meta, rows=rows, wall=float(wf.read_text().split()[0]) if wf.exists()
                            else float("nan"), omax=omax)
    if not res:
        sys.exit("no horn.*.dat")
    ref = res.get("ssdem")
    lines = ["| model | timestep (s) | in the horn (g) | out of the bed (g) | projectile vz (m/s) | "
             "momentum residual | max overlap/r | run (s) | horn mass vs ssdem |",
             "|---|---|---|---|---|---|---|---|---|"]
    for tag, r in res.items():
        last = r["rows"][-1]
        p0 = 0.005 * float(r["meta"]["v"])
        dp = max(abs(row[5]) for row in r["rows"]) / p0
        diff = "" if ref is None or tag == "ssdem" else \
            f"{(last[1] - ref['rows'][-1][1]) / max(ref['rows'][-1][1], 1e-30) * 100:+.0f}%"
        lines.append(f"| {tag.split('.')[0]} | {float(r['meta']['dt']):.3g} | {last[1] * 1000:.2f} | "
                     f"{last[2] * 1000:.2f} | {last[4]:.1f} | {dp:.1e} | {r['omax']:.4f} | "
                     f"{r['wall']:.0f} | {diff} |")
    meta = next(iter(res.values()))["meta"]
    (work / "horn_results.md").write_text(
        f"# Horn shot, examples/sampler (run_horn.py)\n\n5 g tantalum sphere, 300 m/s, horn radius "
        f"{meta['Rh']} m, g = {meta['g']} m/s^2, kn = {float(meta['kn']):.3g} N/m, "
        f"tau = {float(meta['tau']):.3g} s, {float(next(iter(res.values()))['rows'][-1][0]) * 1000:.2f} ms.\n\n"
        "hsdem momentum residual: fix hsdem's walls report no force, so the balance there misses "
        "the floor's and the walls' impulse.\n\n" + "\n".join(lines) + "\n")
    print((work / "horn_results.md").read_text())
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.5))
    for tag, r in res.items():
        t = [row[0] * 1000 for row in r["rows"]]
        a1.plot(t, [row[1] * 1000 for row in r["rows"]], label=tag)
        a2.plot(t, [row[4] for row in r["rows"]], label=tag)
    a1.set_xlabel("time (ms)"); a1.set_ylabel("mass in the horn (g)"); a1.legend(fontsize=8)
    a2.set_xlabel("time (ms)"); a2.set_ylabel("projectile vz (m/s)")
    fig.tight_layout()
    fig.savefig(work / "horn.png", dpi=110)


if __name__ == "__main__":
    main()
