"""Runs examples/hopper for several hole sizes, measures the steady flow rate W, fits Beverloo's law.

    W = C rho sqrt(g) (D - k d)^(5/2)

with rho the GRAIN density (as S12 fit it; the bulk density would be about 0.6 rho and give a C
larger by 1/0.6).  W^(2/5) is linear in D:  W^(2/5) = (C rho sqrt(g))^(2/5) (D - k d), so a
straight-line fit (numpy only) gives C from the slope and k from the intercept.

Run from this folder:   ../../.venv/bin/python run_beverloo.py [--np 2] [--seed 4821] [--no-run]
                        [--ratios 4 4.75 ...] [--Rd 7] [--Hd 36] [--kn 2e4] [--tdis 3]
Writes flow.D<D>.dat (one per hole), beverloo.md (the table) and beverloo.png (the plot).
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
LMP = os.path.join(HERE, "..", "..", "bin", "lmp")
MPIRUN = os.path.join(HERE, "..", "..", ".venv", "bin", "mpirun")
OUT = HERE    # where the runs and results go (--workdir)
d, rho, g = 0.02, 1000.0, 9.81          # must match in.hopper
RATIOS = [4.0, 4.75, 5.5, 6.25, 7.0]    # D/d
S12_C, S12_K = 0.697, 2.32


def beverloo(D, C, k):
    return C * rho * np.sqrt(g) * np.clip(D - k * d, 0, None) ** 2.5


def run(D, args):
    cmd = [MPIRUN, "-np", str(args.np), LMP, "-in", "in.hopper", "-var", "D", f"{D:.4f}",
           "-var", "seed", str(args.seed), "-var", "tdis", str(args.tdis),
           "-var", "Rd", str(args.Rd), "-var", "Hd", str(args.Hd), "-var", "kn", str(args.kn),
           "-log", f"log.D{D:.4f}", "-screen", "none"]
    t0 = time.time()
    subprocess.run(cmd, cwd=OUT, check=True)
    return time.time() - t0


def steady_rate(D, out=None):
    """Linear fit of outflow mass against time over the steady middle part of the discharge.

    Reads flow.D<D>.dat and log.D<D> from the folder out (default: the runs' folder, --workdir).
    Returns W (kg/s), its error, the window's first and last time, the grains out in the window
    and the grains in the hopper when the hole opened."""
    out = OUT if out is None else out
    path = os.path.join(out, f"flow.D{D:.4f}.dat")
    with open(os.path.join(out, f"log.D{D:.4f}")) as f:
        n0 = int(f.read().split("grains out in")[-2].split(" of ")[-1])
    t, m, n = np.loadtxt(path, unpack=True)
    # drop the start-up (the arch forms and the flow accelerates: first 0.3 s and first 5% of the
    # grains) and the end (the bed is low once 50% are out)
    sel = (t > 0.3) & (n > 0.05 * n0) & (n < 0.5 * n0)
    if sel.sum() < 5:
        sel = t > 0.3
    p, cov = np.polyfit(t[sel], m[sel], 1, cov=True)
    return p[0], np.sqrt(cov[0, 0]), t[sel][0], t[sel][-1], int(n[sel][-1] - n[sel][0]), n0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seed", type=int, default=4821)
    ap.add_argument("--tdis", type=float, default=3.0, help="longest discharge simulated (s)")
    ap.add_argument("--no-run", action="store_true", help="only analyse existing flow.*.dat")
    ap.add_argument("--ratios", type=float, nargs="+", default=RATIOS, help="hole sizes D/d")
    ap.add_argument("--Rd", type=int, default=7, help="hopper radius in grain diameters")
    ap.add_argument("--Hd", type=int, default=36, help="hopper height in grain diameters")
    ap.add_argument("--kn", default="2.0e4", help="normal spring constant (N/m)")
    ap.add_argument("--workdir", default=HERE,
                    help="folder for the runs and results (in.hopper is copied there)")
    args = ap.parse_args()
    global OUT
    OUT = os.path.abspath(args.workdir)
    if OUT != HERE:
        os.makedirs(OUT, exist_ok=True)
        shutil.copy(os.path.join(HERE, "in.hopper"), OUT)
    Ds = np.array(args.ratios) * d
    t_all = time.time()
    if not args.no_run:
        for D in Ds:
            wall = run(D, args)
            print(f"D = {D:.4f} m (D/d = {D / d:.2f}): {wall:.1f} s", flush=True)
    rows = [steady_rate(D) for D in Ds]
    W = np.array([r[0] for r in rows])
    dW = np.array([r[1] for r in rows])
    # W^(2/5) = a (D - k d),  a = (C rho sqrt(g))^(2/5)
    # unweighted: the scatter of the points about the line, not the (tiny, correlated) errors of
    # the W's, sets the uncertainties of C and k
    y = W ** 0.4
    (a, b), cov = np.polyfit(Ds, y, 1, cov=True)
    C = a ** 2.5 / (rho * np.sqrt(g))
    k = -b / (a * d)
    # uncertainties, to first order
    sa, sb, sab = np.sqrt(cov[0, 0]), np.sqrt(cov[1, 1]), cov[0, 1]
    sC = 2.5 * C / a * sa
    sk = np.sqrt((b / (a * a * d)) ** 2 * sa ** 2 + (1 / (a * d)) ** 2 * sb ** 2
                 - 2 * (b / (a * a * d)) * (1 / (a * d)) * sab)
    fit = beverloo(Ds, C, k)
    res = (W - fit) / fit
    lines = ["| D (cm) | D/d | W (kg/s) | +- | window (s) | grains in window | Beverloo fit (kg/s) | residual | S12 fit (kg/s) |",
             "|---|---|---|---|---|---|---|---|---|"]
    for D, r, f, e in zip(Ds, rows, fit, res):
        lines.append(f"| {D * 100:.1f} | {D / d:.2f} | {r[0]:.3f} | {r[1]:.3f} | {r[2]:.2f}-{r[3]:.2f} | {r[4]} "
                     f"| {f:.3f} | {e * 100:+.1f}% | {beverloo(D, S12_C, S12_K):.3f} |")
    summary = (f"Fit (grain density rho = {rho:g} kg/m^3, d = {d * 100:g} cm): C = {C:.3f} +- {sC:.3f}, "
               f"k = {k:.2f} +- {sk:.2f}; rms residual {np.sqrt(np.mean(res ** 2)) * 100:.1f}%, "
               f"largest {np.max(np.abs(res)) * 100:.1f}%.  S12: C = {S12_C}, k = {S12_K}.")
    # for comparison with S12: C with k held at S12's 2.32 (least squares in W^(2/5))
    a_k = np.sum(y * (Ds - S12_K * d)) / np.sum((Ds - S12_K * d) ** 2)
    C_k = a_k ** 2.5 / (rho * np.sqrt(g))
    summary += f"  With k held at {S12_K}: C = {C_k:.3f}."
    table = "\n".join(lines) + "\n\n" + summary + "\n"
    with open(os.path.join(OUT, "beverloo.md"), "w") as f:
        f.write(table)
    print(table)
    print("residuals (W - fit)/fit:", " ".join(f"{e * 100:+.2f}%" for e in res))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3))
    Dl = np.linspace(0.9 * Ds.min(), 1.1 * Ds.max(), 200)
    ax.errorbar(Ds * 100, W, yerr=dW, fmt="o", label="pkddem, measured")
    ax.plot(Dl * 100, beverloo(Dl, C, k), "-", label=f"Beverloo fit: C = {C:.3f}, k = {k:.2f}")
    ax.plot(Dl * 100, beverloo(Dl, S12_C, S12_K), "--", label=f"S12 fit: C = {S12_C}, k = {S12_K}")
    ax.set_xlabel("hole diameter D (cm)")
    ax.set_ylabel("flow rate W (kg/s)")
    ax.legend()
    ax.set_title(f"hopper radius {args.Rd * d * 100:g} cm, grains d = {d * 100:g} cm")
    for D in Ds:
        t, m, n = np.loadtxt(os.path.join(OUT, f"flow.D{D:.4f}.dat"), unpack=True)
        bx.plot(t, m, label=f"D/d = {D / d:.2f}")
    bx.set_xlabel("time since the hole opened (s)")
    bx.set_ylabel("mass out (kg)")
    bx.legend()
    fig.suptitle("pkddem: hopper discharge and the Beverloo law")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "beverloo.png"), dpi=100)
    print(f"beverloo.md, beverloo.png written; total {time.time() - t_all:.0f} s")


if __name__ == "__main__":
    sys.exit(main())
