"""Runs examples/hopper for several hole sizes, measures the steady flow rate W, fits Beverloo's law.

    W = C rho sqrt(g) (D - k d)^(5/2)

with rho the GRAIN density (1000 kg/m^3).  S12's recorded C = 0.697 is in the BULK density's
convention (about 610 kg/m^3): their five flow rates, fitted here with the grain density, give
C = 0.435 and k = 2.58, the numbers to compare ours with (S12_C, S12_K).  W^(2/5) is linear in
D:  W^(2/5) = (C rho sqrt(g))^(2/5) (D - k d), so a straight-line fit (numpy only) gives C from
the slope and k from the intercept.

Run from this folder:   ../../.venv/bin/python run_beverloo.py [--np 2] [--seed 4821] [--no-run]
                        [--ratios 4 4.75 ...] [--Rd 7] [--Hd 36] [--kn 2e4] [--kt K] [--et 0.8]
                        [--hfac 30] [--tdrag 1] [--tdis 3] [--out DIR]
Writes flow.D<D>.dat (one per hole), beverloo.md (the table) and beverloo.png (the plot) into
the folder --out (default: run/ here, which git ignores; the committed beverloo.md and
beverloo.png beside this script are written only when asked for, with --out .). The last line
printed is the verdict against the range README.md expects for the default hopper. One hole
gives its W and no fit (two give C and k without uncertainties).
PKDDEM_MPIRUN and PKDDEM_LMP override the MPI launcher and the lmp (docs/install.md).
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
LMP = os.environ.get("PKDDEM_LMP", os.path.join(HERE, "..", "..", "bin", "lmp"))
MPIRUN = os.environ.get("PKDDEM_MPIRUN", os.path.join(HERE, "..", "..", ".venv", "bin", "mpirun"))
DEFAULT_OUT = os.path.join(HERE, "run")
OUT = DEFAULT_OUT    # where the runs and results go (--out)
d, rho, g = 0.02, 1000.0, 9.81          # must match in.hopper
GRAIN_MASS = rho * np.pi / 6 * d ** 3   # kg (4.19 g)
RATIOS = [4.0, 4.75, 5.5, 6.25, 7.0]    # D/d
# S12's hopper of radius 120 cm: hole diameters (m) and flow rates (kg/s; S12 give 1e4 g/s)
S12_D = np.array([0.60, 0.70, 0.80, 0.90, 1.00])
S12_W = np.array([30.29, 46.10, 66.13, 90.27, 119.2]) * 10.0
S12_RECORDED_C, S12_RECORDED_K = 0.697, 2.32     # as S12 state them (bulk density)
S12_BASELINE_W = 13.10                           # kg/s: hopper radius 50 cm, hole radius 10 cm
# What README.md expects of the default hopper (Rd 7, Hd 36, kn 2e4, tdis 3): C in about
# 0.3-0.7 and k in about 1-2.5, residuals of a few percent (the bounds test_hopper.py checks);
# one hole's W within the bed-to-bed scatter (up to 10%) of the committed beverloo.md's.
DEFAULTS = {"Rd": 7, "Hd": 36, "kn": 2.0e4, "kt": -1, "et": 0.8, "hfac": 30, "tdis": 3.0,
            "tdrag": 1.0}
EXPECTED_C, EXPECTED_K, MAX_RESIDUAL, W_SCATTER = (0.25, 0.75), (0.9, 2.6), 0.05, 0.10


def contact_time(kn):
    """in.hopper's tau: the undamped contact time of two grains (s); its steps are tau/hfac."""
    return np.pi * np.sqrt(0.5 * GRAIN_MASS / kn)


def beverloo(D, C, k):
    return C * rho * np.sqrt(g) * np.clip(D - k * d, 0, None) ** 2.5


def run(D, args, seed, folder):
    cmd = [MPIRUN, "-np", str(args.np), LMP, "-in", "in.hopper", "-var", "D", f"{D:.4f}",
           "-var", "seed", str(seed), "-var", "tdis", str(args.tdis),
           "-var", "Rd", str(args.Rd), "-var", "Hd", str(args.Hd), "-var", "kn", str(args.kn),
           "-var", "kt", str(args.kt), "-var", "et", str(args.et), "-var", "hfac", str(args.hfac),
           "-var", "tdrag", str(args.tdrag),
           "-var", "traj_frames", str(args.traj_frames),
           "-log", f"log.D{D:.4f}", "-screen", "none"]
    t0 = time.time()
    subprocess.run(cmd, cwd=folder, check=True)
    return time.time() - t0


def steady_rate(D, out=None, start_fraction=0.05, start_time=0.3):
    """Linear fit of outflow mass against time over the steady middle part of the discharge.

    Reads flow.D<D>.dat and log.D<D> from the folder out (default: the runs' folder, --workdir).
    The window starts after start_time (0.3 s) and after start_fraction of the grains are out (0
    for a bed so large that 0.3 s is the only start-up: S12's baseline), and ends at half of
    them.
    Returns W (kg/s), its error, the window's first and last time, the grains out in the window
    and the grains in the hopper when the hole opened."""
    out = OUT if out is None else out
    path = os.path.join(out, f"flow.D{D:.4f}.dat")
    with open(os.path.join(out, f"log.D{D:.4f}")) as f:
        n0 = int(f.read().split("grains out in")[-2].split(" of ")[-1])
    t, m, n = np.loadtxt(path, unpack=True)
    # drop the start-up (the arch forms and the flow accelerates: first 0.3 s and first 5% of the
    # grains) and the end (the bed is low once 50% are out)
    sel = (t > start_time) & (n > start_fraction * n0) & (n < 0.5 * n0)
    if sel.sum() < 5:
        sel = t > start_time
    p, cov = np.polyfit(t[sel], m[sel], 1, cov=True)
    return p[0], np.sqrt(cov[0, 0]), t[sel][0], t[sel][-1], int(n[sel][-1] - n[sel][0]), n0


def c_with_k(Ds, W, k):
    """Beverloo's C with k held fixed (least squares in W^(2/5)): to compare with S12's C at
    S12's k."""
    y = W ** 0.4
    a = np.sum(y * (Ds - k * d)) / np.sum((Ds - k * d) ** 2)
    return a ** 2.5 / (rho * np.sqrt(g))


def fit_beverloo(Ds, W):
    """Beverloo's C and k from the holes' W, with their uncertainties (None for two holes).

    W^(2/5) = a (D - k d),  a = (C rho sqrt(g))^(2/5): a straight line in D. Unweighted: the
    scatter of the points about the line, not the (tiny, correlated) errors of the W's, sets the
    uncertainties of C and k, and three holes at least are needed to have a scatter."""
    y = W ** 0.4
    if len(Ds) > 2:
        (a, b), cov = np.polyfit(Ds, y, 1, cov=True)
    else:
        (a, b), cov = np.polyfit(Ds, y, 1), None
    C = a ** 2.5 / (rho * np.sqrt(g))
    k = -b / (a * d)
    if cov is None:
        return C, k, None, None
    # uncertainties, to first order
    sa, sb, sab = np.sqrt(cov[0, 0]), np.sqrt(cov[1, 1]), cov[0, 1]
    sC = 2.5 * C / a * sa
    sk = np.sqrt((b / (a * a * d)) ** 2 * sa ** 2 + (1 / (a * d)) ** 2 * sb ** 2
                 - 2 * (b / (a * a * d)) * (1 / (a * d)) * sab)
    return C, k, sC, sk


# S12's five W fitted as ours are (grain density, d = 2 cm): C = 0.435, k = 2.58
S12_C, S12_K = fit_beverloo(S12_D, S12_W)[:2]


def reference_rates():
    """{D/d: W} of the committed beverloo.md beside this script (empty if it is not there)."""
    path = os.path.join(HERE, "beverloo.md")
    if not os.path.isfile(path):
        return {}
    rows = [line.split("|") for line in open(path) if line.startswith("| ") and "D/d" not in line]
    return {round(float(r[2]), 2): float(r[3]) for r in rows}


def verdict(args, Ds, W, fit):
    """One line: the run against what README.md expects of the default hopper."""
    if any(float(getattr(args, key)) != value for key, value in DEFAULTS.items()):
        return "verdict: no expected range for this hopper (README.md's is for the default " \
               "Rd 7, Hd 36, kn 2e4, kt 2/7 kn, et 0.8, hfac 30, tdis 3)"
    if len(Ds) > 2:
        C, k, largest = fit
        growing = bool(np.all(np.diff(W[np.argsort(Ds)]) > 0))
        checks = [EXPECTED_C[0] < C < EXPECTED_C[1], EXPECTED_K[0] < k < EXPECTED_K[1],
                  largest < MAX_RESIDUAL, growing]
        said = (f"C = {C:.3f} (expected {EXPECTED_C[0]}-{EXPECTED_C[1]}), k = {k:.2f} "
                f"(expected {EXPECTED_K[0]}-{EXPECTED_K[1]}), largest residual "
                f"{largest * 100:.1f}% (expected < {MAX_RESIDUAL * 100:.0f}%), W "
                + ("growing with D" if growing else "NOT growing with D (expected growing)"))
        return ("verdict: as expected: " if all(checks) else "verdict: OUTSIDE the expected range: ") + said
    reference = reference_rates()
    parts, ok = [], True
    for D, w in zip(Ds, W):
        ref = reference.get(round(D / d, 2))
        if ref is None:
            parts.append(f"D/d = {D / d:.2f}: W = {w:.3f} kg/s (no reference for this hole)")
            continue
        off = w / ref - 1
        ok = ok and abs(off) <= W_SCATTER
        parts.append(f"D/d = {D / d:.2f}: W = {w:.3f} kg/s, {off * 100:+.1f}% from beverloo.md's {ref:.3f}")
    if all("no reference" in p for p in parts):
        return "verdict: no expected W for these holes; " + "; ".join(parts)
    head = "verdict: as expected (within 10% of the reference): " if ok else \
        "verdict: OUTSIDE the expected 10% of the reference: "
    return head + "; ".join(parts)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seed", type=int, default=4821)
    ap.add_argument("--seeds", type=int, nargs="+",
                    help="several fills: each seed's runs in --out/seed<S>/, W averaged over them "
                         "(its +- their standard error)")
    ap.add_argument("--start-fraction", dest="start_fraction", type=float, default=0.05,
                    help="W's window starts after 0.3 s and this fraction of the grains out "
                         "(default 0.05; lower for beds much larger than the default's)")
    ap.add_argument("--tdis", type=float, default=DEFAULTS["tdis"], help="longest discharge simulated (s)")
    ap.add_argument("--no-run", action="store_true", help="only analyse existing flow.*.dat")
    ap.add_argument("--ratios", type=float, nargs="+", default=RATIOS, help="hole sizes D/d")
    ap.add_argument("--Rd", type=int, default=DEFAULTS["Rd"], help="hopper radius in grain diameters")
    ap.add_argument("--Hd", type=int, default=DEFAULTS["Hd"], help="hopper height in grain diameters")
    ap.add_argument("--kn", default="2.0e4", help="normal spring constant (N/m)")
    ap.add_argument("--kt", default="-1",
                    help="tangential spring constant (N/m; default -1: pair ssdem's 2/7 kn)")
    ap.add_argument("--et", default="0.8", help="tangential restitution (S12's C_t: 0.9295)")
    ap.add_argument("--tdrag", type=float, default=DEFAULTS["tdrag"],
                    help="settling under drag (s): about Hd/40 for lattices over Hd 50")
    ap.add_argument("--hfac", type=int, default=DEFAULTS["hfac"],
                    help="the discharge's step is tau/hfac (the fill's: tau/30)")
    ap.add_argument("--traj-frames", dest="traj_frames", type=int, default=0,
                    help="frames of each hole's OVITO trajectory dump.hopper.D<D> (default 0: "
                         "none; about 17 MB per hole at the deck's own 100)")
    ap.add_argument("--out", "--workdir", dest="out", default=DEFAULT_OUT,
                    help="folder for the runs and results (default: run/ beside this script; "
                         "in.hopper is copied there); '--out .' here writes the committed results")
    args = ap.parse_args()
    global OUT
    OUT = os.path.abspath(args.out)
    seeds = args.seeds or [args.seed]
    folders = [OUT] if args.seeds is None else [os.path.join(OUT, f"seed{s}") for s in seeds]
    for folder in folders:
        if folder != HERE:
            os.makedirs(folder, exist_ok=True)
            shutil.copy(os.path.join(HERE, "in.hopper"), folder)
    Ds = np.array(args.ratios) * d
    t_all = time.time()
    if not args.no_run:
        for seed, folder in zip(seeds, folders):
            for j, D in enumerate(Ds):
                print(f"seed {seed}, hole {j + 1}/{len(Ds)}: D = {D:.4f} m (D/d = {D / d:.2f}) ...",
                      end=" ", flush=True)
                wall = run(D, args, seed, folder)
                print(f"{wall:.1f} s", flush=True)
    per_fill = [[steady_rate(D, out=folder, start_fraction=args.start_fraction) for D in Ds]
                for folder in folders]
    rows = per_fill[0]         # windows and grains of the first fill
    fill_W = np.array([[r[0] for r in fill] for fill in per_fill])     # fills x holes
    W = fill_W.mean(axis=0)
    if len(folders) > 1:       # the fills' scatter
        dW = fill_W.std(axis=0, ddof=1) / np.sqrt(len(folders))
    else:                      # the linear fit's statistical error
        dW = np.array([r[1] for r in rows])
    if len(Ds) > 1:
        C, k, sC, sk = fit_beverloo(Ds, W)
        fit = beverloo(Ds, C, k)
        res = (W - fit) / fit
    else:
        fit = res = None
    lines = ["| D (cm) | D/d | W (kg/s) | +- | W (grains/s) | window (s) | grains in window "
             "| Beverloo fit (kg/s) | residual | S12's W-fit, extrapolated (kg/s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for j, (D, r) in enumerate(zip(Ds, rows)):
        fitted = "-" if fit is None else f"{fit[j]:.3f}"
        residual = "-" if fit is None else f"{res[j] * 100:+.1f}%"
        lines.append(f"| {D * 100:.1f} | {D / d:.2f} | {W[j]:.3f} | {dW[j]:.3f} "
                     f"| {W[j] / GRAIN_MASS:.0f} | {r[2]:.2f}-{r[3]:.2f} | {r[4]} "
                     f"| {fitted} | {residual} | {beverloo(D, S12_C, S12_K):.3f} |")
    if fit is None:
        summary = (f"One hole: W = {W[0]:.3f} +- {dW[0]:.3f} kg/s. No Beverloo fit: C and k need two "
                   f"holes at least (three for their uncertainties).")
    elif sC is None:
        summary = (f"Fit (grain density rho = {rho:g} kg/m^3, d = {d * 100:g} cm): C = {C:.3f}, "
                   f"k = {k:.2f}, through two holes exactly (no uncertainties: three holes at least "
                   f"give them).")
    else:
        summary = (f"Fit (grain density rho = {rho:g} kg/m^3, d = {d * 100:g} cm): C = {C:.3f} +- {sC:.3f}, "
                   f"k = {k:.2f} +- {sk:.2f}; rms residual {np.sqrt(np.mean(res ** 2)) * 100:.1f}%, "
                   f"largest {np.max(np.abs(res)) * 100:.1f}%.")
    summary += (f"  S12's W fitted so: C = {S12_C:.3f}, k = {S12_K:.2f} (as recorded, in the bulk "
                f"density's convention: C = {S12_RECORDED_C}, k = {S12_RECORDED_K}).")
    summary += f"  With k held at S12's {S12_K:.2f}: C = {c_with_k(Ds, W, S12_K):.3f}."
    if len(folders) > 1:
        summary += (f"  W: the mean of {len(folders)} fills (seeds {', '.join(map(str, seeds))}; "
                    "+- their standard error; window and grains: the first fill's); per fill: "
                    + "; ".join(f"D/d {D / d:g}: " + ", ".join(f"{w:.3f}" for w in fill_W[:, j])
                                for j, D in enumerate(Ds)) + ".")
    table = "\n".join(lines) + "\n\n" + summary + "\n"
    with open(os.path.join(OUT, "beverloo.md"), "w") as f:
        f.write(table)
    print(table)
    if res is not None:
        print("residuals (W - fit)/fit:", " ".join(f"{e * 100:+.2f}%" for e in res))

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3))
    Dl = np.linspace(0.9 * Ds.min(), 1.1 * Ds.max(), 200)
    ax.errorbar(Ds * 100, W, yerr=dW, fmt="o", label="pkddem, measured")
    if fit is not None:
        ax.plot(Dl * 100, beverloo(Dl, C, k), "-", label=f"Beverloo fit: C = {C:.3f}, k = {k:.2f}")
    ax.plot(Dl * 100, beverloo(Dl, S12_C, S12_K), "--",
            label=f"S12's W (D/d 30-50) fitted: C = {S12_C:.3f}, k = {S12_K:.2f}")
    ax.set_xlabel("hole diameter D (cm)")
    ax.set_ylabel("flow rate W (kg/s)")
    ax.legend()
    ax.set_title(f"hopper radius {args.Rd * d * 100:g} cm, grains d = {d * 100:g} cm")
    for D in Ds:
        t, m, n = np.loadtxt(os.path.join(folders[0], f"flow.D{D:.4f}.dat"), unpack=True)
        bx.plot(t, m, label=f"D/d = {D / d:.2f}")
    bx.set_xlabel("time since the hole opened (s)")
    bx.set_ylabel("mass out (kg)")
    bx.legend()
    fig.suptitle("pkddem: hopper discharge and the Beverloo law")
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, "beverloo.png"), dpi=100)
    print(f"beverloo.md, beverloo.png written to {OUT}; total {time.time() - t_all:.0f} s")
    print(verdict(args, Ds, W, None if res is None or sC is None
                  else (C, k, float(np.max(np.abs(res))))))


if __name__ == "__main__":
    sys.exit(main())
