"""S12's hopper trends, each run over several fills and judged against the fills' scatter.

S12 (the hopper section) state: W grows as g^0.55; W falls as mu_s goes 0 -> 0.8; W depends
little on eps_n at low C_t; mu_r = mu_t = 0.5 slows the flow; the results are insensitive to h
from 0.75 to 6 us.  And, not S12's, why g's exponent is what it is (the kn sweep: STIFFNESS_NOTE
below), and g's exponent again at S12's own kn 8e4 (gkn) with the kn test there (knS12).
This script runs each at the default hopper of examples/hopper (radius 7 d, lattice 36 d,
3131 grains) through one hole, D = 6.25 d, with S12's contact (kt = 2.29/8 kn, et 0.9295,
en 0.8, mus 0.2, walls as the grains) at kn 2e4 and h = tau/30 unless a sweep varies them, one
fill per seed.  Every value of a sweep fills its own beds (the contact and g shape the packing)
except h: the h sweep discharges the base beds with another step, so its differences are
those of the integration alone.

Verdicts, per sweep, from the W of each fill (a difference is taken fill by fill, seed with
seed, and its standard error is the fills' scatter; SIGNIFICANT = 2 standard errors):
  a trend (g, mu_s, mu_r): PASS if it goes S12's way by at least 2 standard errors, FAIL if it
    goes the other way by as much, WITHIN SCATTER between;
  g's exponent: PASS if within 2 standard errors of 0.55, FAIL if not;
  an insensitivity (eps_n, h): PASS if every change is under LITTLE (5%) of W, FAIL if one is
    over it by more than 2 standard errors, WITHIN SCATTER between.

    ../../.venv/bin/python run_s12_trends.py                # all sweeps, 3 fills: ~25 min, 2 cores
    ../../.venv/bin/python run_s12_trends.py --only mus h   # run some sweeps (the table: all)
    ../../.venv/bin/python run_s12_trends.py --no-run       # only the table and plot
Runs go to s12_trends/<case>/ (log, flow file, run.json with date, CPU, ranks, commit); the
table s12_trends.md and the plot s12_trends.png beside this script.  Each LAMMPS run is serial;
--jobs N runs N at once (default 2).  Exit status 1 unless every verdict is PASS.
"""
import argparse
import concurrent.futures as cf
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import hopper_runs as hr  # noqa: E402
import run_beverloo as rb  # noqa: E402

TABLES = HERE
RUNS = os.path.join(HERE, "s12_trends")
OUTPUTS = (RUNS, os.path.join(TABLES, "s12_trends.md"),      # left out of run.json's dirty mark
           os.path.join(TABLES, "s12_trends.png"))
D = 6.25 * rb.d
SEEDS = [4821, 5903, 7717]
G = 9.81
# gfill: the g the bed settled under, where not the discharge's (0: the discharge's)
BASE = {"kn": 2.0e4, "kt": 2.29e4 / 8.0e4 * 2.0e4, "et": 0.9295, "en": 0.8, "mus": 0.2,
        "mur": 0.0, "mut": 0.0, "g": G, "hfac": 30, "gfill": 0}
SIGNIFICANT = 2.0
LITTLE = 0.05
S12_G_EXPONENT = 0.55
S12_KN = 8.0e4

# sweep: (what varies, its values, S12's statement, kind of verdict)
SWEEPS = {
    "g":   ("g", [G / 4, G / 2, G], "W grows as g^0.55", "exponent"),
    "mus": ("mus", [0.0, 0.2, 0.4, 0.8], "W falls as mu_s goes from 0 to 0.8", "falls"),
    "mur": ("mur", [0.0, 0.5], "mu_r = mu_t = 0.5 slows the flow", "falls"),
    "en":  ("en", [0.5, 0.8, 0.95], "little dependence on eps_n at low C_t", "little"),
    "h":   ("hfac", [15, 30, 60, 120], "insensitive to h from 0.75 to 6 us", "little"),
    # not S12's: the test of why g's exponent is what it is (STIFFNESS_NOTE)
    "kn":  ("kn", [BASE["kn"], 4 * BASE["kn"]],
            "(not S12's) W(g, 4 kn) = 2 W(g/4, kn), and g's exponent = 1/2 - dlnW/dln kn",
            "stiffness"),
    "gbed": ("g", [G / 4, G / 2, G],
             "(not S12's) W grows as g^0.55 if every bed settles at g and only the discharge "
             "changes g", "exponent"),
    # S12's own kn (their trends' stiffness) for the g sweep: the kn sweep's runs at g serve
    "gkn": ("g", [G / 4, G / 2, G], "W grows as g^0.55, at S12's kn 8e4", "exponent"),
    # the kn sweep's test at S12's kn, against gkn's g/4 (its kn 8e4 runs are gkn's at g)
    "knS12": ("kn", [S12_KN, 4 * S12_KN],
              "(not S12's) W(g, 4 kn) = 2 W(g/4, kn) at S12's kn 8e4, and g's exponent = "
              "1/2 - dlnW/dln kn", "stiffness"),
}
# a stiffness sweep's g sweep: the one whose g/4 runs are at its lower kn
STIFFNESS_AGAINST = {"kn": "g", "knS12": "gkn"}
# STIFFNESS_NOTE: the deck scales its fill and settling with g (stages as 1/sqrt(g), drag as sqrt(g)) and its
# step with the contact time, so that W = sqrt(g) F(K) with K = kn d / (m g), the spring's
# force at one diameter's overlap over a grain's weight, the one other group that changes with
# g: g/4 at kn is 4 kn at g in scaled time.  g's exponent over g/4..g is then
# 1/2 - ln(W(g, 4 kn) / W(g, kn)) / ln 4, a statement about the stiffness alone.
EQUAL = 0.01        # the scaling's two sides agree within this (an exponent of 0.007 over 4x)


def case_parameters(sweep, value):
    p = dict(BASE)
    key = SWEEPS[sweep][0]
    p[key] = value
    if key == "mur":
        p["mut"] = value        # S12 vary rolling and twisting friction together
    if sweep == "gkn":
        p["kn"] = S12_KN
    if key == "kn" or sweep == "gkn":
        p["kt"] = BASE["kt"] / BASE["kn"] * p["kn"]     # S12's kt/kn
    if sweep == "gbed" and value != G:
        p["gfill"] = G
    return p


def case_name(params, seed):
    """The folder of a case: its parameters that differ from BASE, and the seed."""
    diff = [f"{k}{params[k]:g}" for k in sorted(params) if params[k] != BASE[k]]
    return ".".join(diff or ["base"]) + f".s{seed}"


def bed_name(params, seed):
    """Cases that differ only in h, or in the discharge's g from the fill's (gfill), discharge
    the same bed: the one of the case that fills it."""
    fill = dict(params, hfac=BASE["hfac"], gfill=0)
    if params["gfill"]:
        fill["g"] = params["gfill"]
    return case_name(fill, seed) + ".restart"


def fills_own_bed(name, params, seed):
    return bed_name(params, seed) == name + ".restart"


def deck_variables(params, seed):
    tdis = 3.0 * np.sqrt(G / params["g"])       # the same discharge in g's own time
    v = {"seed": seed, "tdis": f"{tdis:.4g}",
         "bed": os.path.join(RUNS, "beds", bed_name(params, seed))}
    for key in ("kn", "kt", "et", "en", "mus", "mur", "mut", "g", "hfac"):
        v[key] = f"{params[key]:.6g}"
    return v


def all_cases(sweeps):
    """{name: (params, seed)}, fills first (a case whose bed another case fills comes after it)."""
    cases = {}
    for sweep in sweeps:
        for value in SWEEPS[sweep][1]:
            for seed in SEEDS:
                p = case_parameters(sweep, value)
                cases[case_name(p, seed)] = (p, seed)
    return dict(sorted(cases.items(),
                       key=lambda kv: not fills_own_bed(kv[0], kv[1][0], kv[1][1])))


def run_all(cases, jobs):
    os.makedirs(os.path.join(RUNS, "beds"), exist_ok=True)
    todo = [n for n in cases if not hr.complete(os.path.join(RUNS, n), D)]
    fills = [n for n in todo if fills_own_bed(n, *cases[n])]
    reuses = [n for n in todo if n not in fills]

    def one(name):
        params, seed = cases[name]
        wall = hr.run_case(os.path.join(RUNS, name), D, deck_variables(params, seed), 1,
                           OUTPUTS)
        print(f"{name}: {wall:.0f} s", flush=True)

    for batch in (fills, reuses):          # the h and gbed cases need the base beds
        with cf.ThreadPoolExecutor(max_workers=jobs) as pool:
            list(pool.map(one, batch))


def rates(cases, scaled_start=False):
    """{name: W} of the complete cases; scaled_start: W's window starts 0.3 s sqrt(g0/g), not
    0.3 s (the same start in each g's own time)."""
    out = {}
    for name, (params, _) in cases.items():
        folder = os.path.join(RUNS, name)
        if hr.complete(folder, D):
            start = 0.3 * np.sqrt(G / params["g"]) if scaled_start else 0.3
            out[name] = rb.steady_rate(D, out=folder, start_time=start)[0]
    return out


def zscore(mean, se):
    """mean / se; a difference without scatter (se 0) is infinitely significant unless it is 0."""
    if se > 0:
        return mean / se
    return 0.0 if mean == 0 else float(np.copysign(np.inf, mean))


def judge_stiffness(values, table, g_table):
    """The scaling W(g, 4 kn) = 2 W(g/4, kn), fill by fill, and the g exponent it predicts
    (values: kn and 4 kn; g_table: the g sweep at kn)."""
    kn, kn4 = values
    seeds = [s for s in SEEDS if s in table.get(kn, {}) and s in table.get(kn4, {})
             and s in g_table.get(G / 4, {})]
    if len(seeds) < 2:
        return "NOT RUN", (f"{len(seeds)} complete fills of kn {kn:g}, {kn4:g} and g/4 "
                           f"(2 at least)")
    stiff = np.array([table[kn4][s] for s in seeds])
    soft = np.array([table[kn][s] for s in seeds])
    low_g = np.array([g_table[G / 4][s] for s in seeds])
    m, se = hr.mean_and_error(stiff / (2 * low_g) - 1)
    predicted, pse = hr.mean_and_error(0.5 - np.log(stiff / soft) / np.log(4))
    verdict = "PASS" if abs(m) < EQUAL or abs(zscore(m, se)) <= SIGNIFICANT else "FAIL"
    return verdict, (f"W(g, kn {kn4:g}) / (2 W(g/4, kn {kn:g})) - 1 = {m * 100:+.2f} +- "
                     f"{se * 100:.2f}% ({len(seeds)} fills; equal: within {EQUAL * 100:g}% or "
                     f"{SIGNIFICANT:g} standard errors); the g exponent this kn dependence "
                     f"predicts, 1/2 - ln(W(kn {kn4:g}) / W(kn {kn:g})) / ln 4 = {predicted:.3f} "
                     f"+- {pse:.3f}; S12's {S12_G_EXPONENT} would need W to fall by "
                     f"{(4 ** (S12_G_EXPONENT - 0.5) - 1) * 100:.0f}% from kn {kn:g} to "
                     f"{kn4:g}")


def judge(sweep, table, tables=None):
    """Verdict and detail for one sweep; table[value][seed] = W (tables: every sweep's, for a
    stiffness sweep, which is judged against its g sweep's: STIFFNESS_AGAINST)."""
    key, values, statement, kind = SWEEPS[sweep]
    if kind == "stiffness":
        return judge_stiffness(values, table, (tables or {}).get(STIFFNESS_AGAINST[sweep], {}))
    seeds = [s for s in SEEDS if all(s in table.get(v, {}) for v in values)]
    if len(seeds) < 2:
        return "NOT RUN", f"{len(seeds)} complete fills of the {len(SEEDS)} (2 at least)"
    W = np.array([[table[v][s] for s in seeds] for v in values])     # values x fills
    if kind == "exponent":
        x = np.log(values)
        per_fill = [np.polyfit(x, np.log(W[:, j]), 1)[0] for j in range(len(seeds))]
        p, se = hr.mean_and_error(per_fill)
        z = zscore(p - S12_G_EXPONENT, se)
        verdict = "PASS" if abs(z) <= SIGNIFICANT else "FAIL"
        return verdict, (f"exponent {p:.3f} +- {se:.3f} over g/4..g ({len(seeds)} fills), "
                         f"{z:+.1f} standard errors from S12's {S12_G_EXPONENT}")
    if kind == "falls":
        drop = W[0] - W[-1]                        # first value minus last, fill by fill
        d, se = hr.mean_and_error(drop)
        steps = [hr.mean_and_error(W[i + 1] - W[i]) for i in range(len(values) - 1)]
        rises = [zscore(m, e) for m, e in steps if zscore(m, e) >= SIGNIFICANT]
        z = zscore(d, se)
        verdict = ("FAIL" if z <= -SIGNIFICANT or rises else
                   "PASS" if z >= SIGNIFICANT else "WITHIN SCATTER")
        return verdict, (f"W({key} {values[0]:g}) - W({key} {values[-1]:g}) = {d:.3f} +- "
                         f"{se:.3f} kg/s ({z:+.1f} standard errors)"
                         + (f"; a step rises by {max(rises):.1f} standard errors" if rises else ""))
    # "little": every value against the base value, relative to the base W
    base = values.index(BASE[key])
    worst, parts, failing = 0.0, [], False
    for i, v in enumerate(values):
        if i == base:
            continue
        rel = (W[i] - W[base]) / W[base]
        m, se = hr.mean_and_error(rel)
        worst = max(worst, abs(m))
        failing |= abs(m) > LITTLE and zscore(abs(m) - LITTLE, se) >= SIGNIFICANT
        parts.append(f"{key} {v:g}: {m * 100:+.1f} +- {se * 100:.1f}%")
    verdict = "FAIL" if failing else ("PASS" if worst < LITTLE else "WITHIN SCATTER")
    return verdict, f"against {key} {values[base]:g}: " + "; ".join(parts) + \
        f" (little: under {LITTLE * 100:.0f}%)"


def sweep_table(cases, W, sweep):
    """table[value][seed] = W of the sweep's complete cases."""
    key, values = SWEEPS[sweep][:2]
    table = {}
    for name, (params, seed) in cases.items():
        if name in W and params in [case_parameters(sweep, v) for v in values]:
            table.setdefault(params[key], {})[seed] = W[name]
    return table


def report(cases, W, sweeps, W_scaled):
    L = ["# S12's hopper trends",
         "",
         "Written by `run_s12_trends.py` (set-up and verdict rules in its head). "
         "Hopper radius 7 d, "
         f"hole D = {D / rb.d:g} d, grains d = 2 cm of 1000 kg/m^3, S12's contact at kn 2e4, "
         f"{len(SEEDS)} fills (seeds {', '.join(map(str, SEEDS))}); W in kg/s.",
         ""]
    records = [hr.read_record(os.path.join(RUNS, n)) for n in W]
    if records:
        dates = sorted({r["date"] for r in records})
        L.append(f"Runs: {', '.join(dates)}; CPU {', '.join(sorted({r['cpu'] for r in records}))}; "
                 f"{records[0]['ranks']} rank each; commit "
                 f"{', '.join(sorted({r['commit'] for r in records}))}.")
        L.append("")
    verdicts = {}
    columns = (len(sweeps) + 1) // 2          # two rows of panels
    fig, axes = plt.subplots(2, columns, figsize=(4 * columns, 7.2), squeeze=False)
    for ax in axes.flat[len(sweeps):]:
        ax.set_visible(False)
    tables = {sweep: sweep_table(cases, W, sweep) for sweep in sweeps}
    for ax, sweep in zip(axes.flat, sweeps):
        key, values, statement, kind = SWEEPS[sweep]
        table = tables[sweep]
        verdict, detail = judge(sweep, table, tables)
        if kind == "exponent":      # does the window's start, not scaled with g, matter?
            scaled = sweep_table(cases, W_scaled, sweep)
            detail += ("; with W's window starting 0.3 s sqrt(g0/g) instead of 0.3 s: "
                       + judge(sweep, scaled)[1].split(" over ")[0])
        verdicts[sweep] = verdict
        L.append(f"## {sweep}: " + (statement if statement.startswith("(not S12") else f"S12: {statement}"))
        L.append("")
        L.append(f"| {key} | " + " | ".join(f"W seed {s}" for s in SEEDS) + " | mean | +- |")
        L.append("|---|" + "---|" * (len(SEEDS) + 2))
        means, errors = [], []
        for v in values:
            row = [table.get(v, {}).get(s) for s in SEEDS]
            have = [w for w in row if w is not None]
            m, e = hr.mean_and_error(have) if have else (float("nan"), float("nan"))
            means.append(m)
            errors.append(e)
            L.append(f"| {v:g} | " + " | ".join("-" if w is None else f"{w:.3f}" for w in row)
                     + f" | {m:.3f} | {e:.3f} |")
        L.append("")
        L.append(f"**{verdict}**: {detail}.")
        L.append("")
        ax.errorbar(values, means, yerr=errors, fmt="o-")
        for j, s in enumerate(SEEDS):
            ax.plot(values, [table.get(v, {}).get(s, np.nan) for v in values], ".",
                    color=f"C{j + 1}")
        if kind == "exponent":
            ax.set_xscale("log")
            ax.set_yscale("log")
            ref = means[-1] * (np.array(values) / values[-1]) ** S12_G_EXPONENT
            ax.plot(values, ref, "k--", label="g^0.55 (S12)")
            ax.legend(fontsize=8)
        against = tables.get(STIFFNESS_AGAINST.get(sweep), {})
        if kind == "stiffness" and G / 4 in against:
            low_g = [2 * w for w in against[G / 4].values()]
            ax.plot([values[-1]] * len(low_g), low_g, "kx", label=f"2 W(g/4, kn {values[0]:g})")
            ax.set_xscale("log")
            ax.legend(fontsize=8)
        ax.set_xlabel(key)
        ax.set_ylabel("W (kg/s)")
        ax.set_title(f"{sweep}: {verdict}", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(TABLES, "s12_trends.png"), dpi=100)
    L.append("![the sweeps](s12_trends.png)")
    text = "\n".join(L) + "\n"
    with open(os.path.join(TABLES, "s12_trends.md"), "w") as f:
        f.write(text)
    print(text)
    return verdicts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--only", nargs="+", choices=list(SWEEPS), help="these sweeps only")
    ap.add_argument("--jobs", type=int, default=2, help="serial LAMMPS runs at once")
    ap.add_argument("--no-run", action="store_true", help="only the table and the plot")
    args = ap.parse_args()
    if not args.no_run:
        run_all(all_cases(args.only or list(SWEEPS)), args.jobs)
    # the table and plot: every sweep, from whatever runs are complete
    cases = all_cases(list(SWEEPS))
    verdicts = report(cases, rates(cases), list(SWEEPS), rates(cases, scaled_start=True))
    for sweep, verdict in verdicts.items():
        print(f"{verdict} {sweep}")
    return 0 if all(v == "PASS" for v in verdicts.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
