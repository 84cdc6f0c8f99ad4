#!/usr/bin/env python3
"""The flight-like shot of examples/sampler: a 5 g tantalum sphere at 300 m/s into a bed under a
sampler horn in 1e-5 g, with soft spheres (pair_style ssdem, the reference) and hard spheres
(fix hsdem at two timesteps). Writes horn_results.md (mass in the horn, projectile speed,
momentum balance, largest overlap, run time, and the hard-sphere runs' difference from the
soft-sphere one) and horn.png (mass entering the horn against time).

    ../../.venv/bin/python run_horn.py                  # reduced: 3 cm horn, 1 ms (a few minutes)
    ../../.venv/bin/python run_horn.py --no-run
    ../../.venv/bin/python run_horn.py --var Rh 0.10 --var Rc 0.12 --var Hc 0.08 --var tend 0.003   # flight size
    ../../.venv/bin/python run_horn.py --mesh           # ssdem: the analytic horn against the STL mesh

--mesh [SIDES] runs the ssdem shot twice on the same bed, with the analytic `cylinder-finite`
horn and with the horn as an STL mesh of SIDES (256) sides written by make_horn_stl.py
(`fix wall/pkd stl`, in.horn's `horn_mesh SIDES`), and, as a control, with the analytic horn
moved in by the faceting error; writes them side by side, with their time per step, as the
section "The horn as an STL mesh" of horn_results.md (the rest of the file is kept).
"""

import argparse
import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import make_horn_stl  # noqa: E402
import run_sweeps  # noqa: E402  (its lmp() and env())
sys.path.insert(0, str(run_sweeps.ROOT / "bench"))
from benchlib import cpu_name, git_commit_marked, last_timed_run  # noqa: E402

HERE = run_sweeps.HERE
OUTPUTS = ("examples/sampler/horn_results.md", "examples/sampler/horn.png")  # its own, rewritten


def read(path):
    lines = path.read_text().splitlines()
    meta = dict(zip(*[iter(lines[0].split(":", 1)[1].split())] * 2))
    rows = [list(map(float, ln.split())) for ln in lines if ln and not ln.startswith("#")]
    return meta, rows


MESH_SECTION = "## The horn as an STL mesh (run_horn.py --mesh)"


def loop_time(log):
    """(seconds, ranks, steps) of the last run with steps in a LAMMPS log, and the Modify
    time (the fixes: the walls, the integrator, gravity) of its breakdown."""
    run = last_timed_run(log.read_text())
    return run["loop"], run["ranks"], run["steps"], run["sections"]["Modify"]


def build_time():
    plugin = run_sweeps.ROOT / "build" / "pkddemplugin.so"
    return (time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime(plugin.stat().st_mtime))
            if plugin.exists() else "unknown")


def run_mesh(args, work, v, bed):
    """The ssdem shot with the analytic horn and with the STL mesh horn, on the same bed."""
    rh, lh = float(v["Rh"]), float(v.get("Lh", 0.1))
    # the name in.horn builds from its Rh and Lh as given
    stl = work / f"horn.R{v['Rh']}.L{v.get('Lh', 0.1)}.n{args.mesh}.stl"
    nfacets = make_horn_stl.write_horn_stl(stl, rh, lh, args.mesh)
    err = make_horn_stl.faceting_error(rh, args.mesh)
    name = f"target.d0.005.R{bed['Rc']}.H{bed['Hc']}.s4821.v300.restart"
    if not (work / name).exists():
        _, w = run_sweeps.lmp("in.target", work, dict(v=300, **bed), "log.target.horn")
        print(f"target: {w:.0f} s", flush=True)
    # a control: the analytic horn moved in by the faceting error (the facets' mid radius,
    # Rh cos(pi/SIDES)); the mass in the horn is still counted within Rh
    rh_mid = rh * math.cos(math.pi / args.mesh)
    runs = [("ssdem", "analytic `cylinder-finite`", {}),
            ("ssdem_mesh", f"STL mesh, {args.mesh} sides, {nfacets} facets",
             dict(horn_mesh=args.mesh)),
            ("ssdem_rhmid", f"analytic, radius Rh cos(pi/{args.mesh}) = {rh_mid:.7g} m "
             "(control)", dict(Rh_wall=repr(rh_mid)))]
    rows = []
    load0 = " ".join(Path("/proc/loadavg").read_text().split()[:3])
    for tag, label, opt in runs:
        _, w = run_sweeps.lmp("in.horn", work, dict(model="ssdem", tag=tag, **v, **opt),
                              f"log.horn.{tag}")
        loop, ranks, steps, modify = loop_time(work / f"log.horn.{tag}")
        meta, data = read(work / f"horn.{tag}.dat")
        ov = work / f"overlap.horn.{tag}.dat"
        omax = max(float(ln.split()[1]) for ln in ov.read_text().splitlines()
                   if ln and not ln.startswith("#"))
        rows.append(dict(tag=tag, label=label, meta=meta, last=data[-1], wall=w, loop=loop,
                         ranks=ranks, steps=steps, modify=modify, omax=omax,
                         dp=max(abs(r[5]) for r in data) / (0.005 * float(meta["v"]))))
        print(f"horn {tag}: {w:.0f} s, {1e3 * loop / steps:.3f} ms per step", flush=True)
    ref = rows[0]["last"]
    load1 = " ".join(Path("/proc/loadavg").read_text().split()[:3])
    lines = [MESH_SECTION, "",
             f"{time.strftime('%Y-%m-%d %H:%M %Z')}, {cpu_name()} (load average "
             f"{load0} before, {load1} after: the 2 cores shared), {rows[0]['ranks']} MPI rank, "
             f"git {git_commit_marked(run_sweeps.ROOT, outputs=OUTPUTS)}, build/ of "
             f"{build_time()}, the shot above (ssdem, "
             f"{float(rows[0]['last'][0]) * 1e3:.2f} ms, {rows[0]['steps']} steps) on one bed, "
             f"run twice: with the analytic horn and with the horn as an STL mesh written by "
             f"make_horn_stl.py (radius {rh:g} m, length {lh:g} m; faceting error "
             f"Rh (1 - cos(pi/{args.mesh})) = {err:.2g} m, {err / 0.0025:.2%} of a grain's "
             f"radius). Modify is the fixes' time (the three walls, the integrator, gravity); "
             f"the horn's share is the difference between the rows. The control row moves the "
             f"analytic horn in by the faceting error: how much a change of that size alone "
             f"changes the shot.", "",
             "| horn | in the horn (g) | out of the bed (g) | projectile vz (m/s) | momentum "
             "residual | max overlap/r | run (s) | ms per step | Modify, ms per step | horn "
             "mass vs analytic |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        last = r["last"]
        diff = "" if r is rows[0] else f"{(last[1] - ref[1]) / max(ref[1], 1e-30) * 100:+.1f}%"
        lines.append(f"| {r['label']} | {last[1] * 1000:.2f} | {last[2] * 1000:.2f} | "
                     f"{last[4]:.2f} | {r['dp']:.1e} | {r['omax']:.4f} | {r['wall']:.0f} | "
                     f"{1e3 * r['loop'] / r['steps']:.3f} | {1e3 * r['modify'] / r['steps']:.3f} |"
                     f" {diff} |")
    section = "\n".join(lines) + "\n"
    md = work / "horn_results.md"
    old = md.read_text() if md.exists() else "# Horn shot, examples/sampler (run_horn.py)\n"
    head, _, _ = old.partition(MESH_SECTION)
    md.write_text(head.rstrip("\n") + "\n\n" + section)
    print(section)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--mesh", type=int, nargs="?", const=256, default=None, metavar="SIDES",
                    help="compare the analytic horn with an STL mesh horn of SIDES (256) sides "
                         "(ssdem only)")
    ap.add_argument("--workdir", type=Path, default=HERE)
    ap.add_argument("--no-run", action="store_true")
    ap.add_argument("--var", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"))
    args = ap.parse_args()
    work = args.workdir.resolve()
    work.mkdir(parents=True, exist_ok=True)
    v = dict(Rc=0.04, Hc=0.05, Rh=0.03, tend=0.001)
    v.update({k: val for k, val in args.var})
    bed = {k: v[k] for k in ("Rc", "Hc")}
    if args.mesh:
        run_mesh(args, work, v, bed)
        return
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
    md = work / "horn_results.md"
    # the --mesh section, if there is one, is kept
    mesh_part = (MESH_SECTION + md.read_text().partition(MESH_SECTION)[2]
                 if md.exists() and MESH_SECTION in md.read_text() else "")
    md.write_text(
        f"# Horn shot, examples/sampler (run_horn.py)\n\n5 g tantalum sphere, 300 m/s, horn radius "
        f"{meta['Rh']} m, g = {meta['g']} m/s^2, kn = {float(meta['kn']):.3g} N/m, "
        f"tau = {float(meta['tau']):.3g} s, {float(next(iter(res.values()))['rows'][-1][0]) * 1000:.2f} ms.\n\n"
        "hsdem momentum residual: fix hsdem's walls report no force, so the balance there misses "
        "the floor's and the walls' impulse.\n\n" + "\n".join(lines) + "\n"
        + ("\n" + mesh_part if mesh_part else ""))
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
