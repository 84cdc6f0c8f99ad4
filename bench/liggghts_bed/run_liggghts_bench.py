"""Time per atom-step of pair_style ssdem in LIGGGHTS 3.8 (pkddem-liggghts) and in LAMMPS (the
plugin), side by side with LIGGGHTS's stock granular pair styles, on THE dense bed of the LAMMPS
benchmark (bench/ssdem_bed/in.bed, docs/bench_ssdem.md): 16,000 settled, touching glass
beads (d 0.96-1.00 mm, 2500 kg/m^3) on a floor under gravity, in a periodic 28 x 28 mm box. Both
engines read the same data file, bench/results/ssdem_bed.data (written by in.bed's
`-var style settle` if it is missing; LIGGGHTS 3.8's read_data reads LAMMPS's write_data file as
it is: the script checks that every radius, mass, position, velocity and spin comes in unchanged).

Timed, 1 MPI rank, the configurations interleaved, best of --repeats (3):
  LIGGGHTS  gran model hooke/stiffness tangential history      (absolute_damping on: C_n, C_t)
  LIGGGHTS  ... + rolling_friction cdt                            (coefficientRollingFriction mur)
  LIGGGHTS  ssdem (kn kt en et mus), ssdem (+ mur mut)
  LAMMPS    ssdem plain / full, and stock gran/hooke/history      (bench/ssdem_bed/in.bed as is)
  LIGGGHTS  ssdem plain / full with fix wall/pkd as the floor     (supplementary; --no-pkd-wall)
The coefficients are in.bed's: kn 100 N/m, kt 2/7 kn, en = et = 0.8, mus 0.5, mur = mut 0.05;
C_n = 2 zeta_n sqrt(kn m_eff), C_t = 2 zeta_t sqrt(kt m_eff) with m_eff of two beads of the mean
diameter (in.bed's Cn, Ct; gran/hooke/history takes gamma = C / m_eff), given to LIGGGHTS's stock
pair as gamman_abs / gammat_abs (absolute_damping on), as tests/integration/test_liggghts_ssdem.py
does. The floor of every LIGGGHTS run whose row does not say wall/pkd is LIGGGHTS's stock
`fix wall/gran model hooke/stiffness tangential history primitive type 1 zplane 0.0` (LIGGGHTS
accepts it beside pair ssdem), with mass-scaled dashpots gamman = C_n/m_eff, gammat = C_t/m_eff
(absolute_damping off: C = m_i gamma, the wall's m_eff being the bead's mass), which is in.bed's
LAMMPS floor `fix wall/gran hooke/history kn kt gn gt mus 1 zplane 0.0 NULL`. Timestep 5 us,
`neighbor 1.0e-4 bin`, `neigh_modify delay 0 every 1 check yes`, gravity 9.81, fix nve/sphere,
--warmup (100) untimed steps (ssdem's rolling and twisting terms are live after one contact time),
then --steps (1000) timed steps. LIGGGHTS decks run `newton off` (ssdem then uses LIGGGHTS's
granular list); in.bed runs LAMMPS with `newton on` (ssdem and stock then use newton lists).

Reported per configuration: the total (Loop time) and the Pair time per atom-step, so that the
floor (a fix: LAMMPS Modify, LIGGGHTS Other) does not decide the comparison.

    .venv/bin/python bench/liggghts_bed/run_liggghts_bench.py [--steps 1000] [--repeats 3]
    .venv/bin/python bench/liggghts_bed/run_liggghts_bench.py --small   # the first, small case

Writes bench/results/liggghts_bed.md (--small: liggghts_bed_small.md, the periodic 2048-atom
block without a floor of the first benchmark); logs go to bench/results/liggghts_bed_*.log
(git-ignored), LIGGGHTS decks to tests/integration/work/liggghts/bed/ (git-ignored).
"""

import argparse
import math
import os
import random
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "integration"))
import pkdtest  # noqa: E402
import liggghts_engine as tl  # noqa: E402  (engines' environments, decks' heads, dump lines)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchlib import cpu_name, last_timed_run, run_on_own_core, run_timed  # noqa: E402
from benchlib import startup_idle as benchlib_startup_idle  # noqa: E402

RESULTS = ROOT / "bench" / "results"
BED_DECK = ROOT / "bench" / "ssdem_bed" / "in.bed"
BED_DATA = RESULTS / "ssdem_bed.data"
LMP = ROOT / "bin" / "lmp"
LIGGGHTS = ROOT / "bin" / "pkddem-liggghts"
WORKDIR = tl.WORK / "bed"

# ---------------------------------------------------------------------------------------------
# the dense bed (in.bed's material and run settings)

BED = dict(kn=100.0, en=0.8, et=0.8, mus=0.5, mur=0.05, mut=0.05, rho=2500.0, dmin=0.96e-3,
           d0=1.0e-3, dt=5.0e-6, skin=1.0e-4, g=9.81)
BED["kt"] = 2.0 / 7.0 * BED["kn"]


def bed_coefficients():
    """in.bed's C_n, C_t (absolute, N s/m) and gamma_n, gamma_t = C / m_eff (1/s)"""
    b = BED
    dmean = 0.5 * (b["dmin"] + b["d0"])
    meff = 0.5 * (math.pi / 6.0 * b["rho"] * dmean ** 3)
    cn = 2.0 * pkdtest.damping_ratio(b["en"]) * math.sqrt(b["kn"] * meff)
    ct = 2.0 * pkdtest.damping_ratio(b["et"]) * math.sqrt(b["kt"] * meff)
    return {"meff": meff, "Cn": cn, "Ct": ct, "gn": cn / meff, "gt": ct / meff}


# (engine, style, floor): the timed configurations, in the order they are interleaved
CONFIGS = [("liggghts", "stock_hooke", "wall/gran"), ("liggghts", "stock_hooke_cdt", "wall/gran"),
           ("liggghts", "ssdem_plain", "wall/gran"), ("liggghts", "ssdem_full", "wall/gran"),
           ("lammps", "ssdem_plain", "wall/gran"), ("lammps", "ssdem_full", "wall/gran"),
           ("lammps", "hooke_history", "wall/gran"),
           ("liggghts", "ssdem_plain", "wall/pkd"), ("liggghts", "ssdem_full", "wall/pkd")]
LABELS = {
    ("liggghts", "stock_hooke"): "gran model hooke/stiffness tangential history",
    ("liggghts", "stock_hooke_cdt"): "... + rolling_friction cdt",
    ("liggghts", "ssdem_plain"): "ssdem (en, et, mus)",
    ("liggghts", "ssdem_full"): "ssdem (+ mur, mut)",
    ("lammps", "ssdem_plain"): "ssdem (en, et, mus)",
    ("lammps", "ssdem_full"): "ssdem (+ mur, mut)",
    ("lammps", "hooke_history"): "gran/hooke/history (stock LAMMPS)",
}
FLOORS = {
    ("liggghts", "wall/gran"): "stock `wall/gran model hooke/stiffness tangential history`",
    ("liggghts", "wall/pkd"): "`wall/pkd plane origin 0 0 0 orient 0 0 1`",
    ("lammps", "wall/gran"): "stock `wall/gran hooke/history` (in.bed)",
}


def key(cfg):
    return "_".join(c.replace("/", "") for c in cfg)


def liggghts_pair_lines(style):
    b = BED
    if style.startswith("ssdem"):
        coeff = (f"kn {b['kn']!r} kt {b['kt']!r} en {b['en']!r} et {b['et']!r} mus {b['mus']!r}")
        if style == "ssdem_full":
            coeff += f" mur {b['mur']!r} mut {b['mut']!r}"
        return f"pair_style ssdem\npair_coeff * * {coeff}\n"
    extra = " rolling_friction cdt" if style == "stock_hooke_cdt" else ""
    return (f"pair_style gran model hooke/stiffness tangential history{extra} "
            "absolute_damping on\npair_coeff * *\n")


def liggghts_bed_deck(style, floor, warmup, steps, check_dump=None):
    """The LIGGGHTS deck of one configuration; check_dump: `run 0` and a dump of what read_data
    read (the data file check) instead of the timed runs."""
    b, c = BED, bed_coefficients()
    # the materials of the stock pair (absolute C_n, C_t) and of the stock floor (mass-scaled
    # gamma = C / m_eff: C = m_i gamma at the wall, as in.bed's LAMMPS floor); ssdem ignores them
    # (the stock floor beside ssdem reads them), fix wall/pkd takes ssdem's
    mats = (f"fix m1 all property/global kn peratomtypepair 1 {b['kn']!r}\n"
            f"fix m2 all property/global kt peratomtypepair 1 {b['kt']!r}\n"
            f"fix m3 all property/global gamman_abs peratomtypepair 1 {c['Cn']!r}\n"
            f"fix m4 all property/global gammat_abs peratomtypepair 1 {c['Ct']!r}\n"
            f"fix m5 all property/global gamman peratomtypepair 1 {c['gn']!r}\n"
            f"fix m6 all property/global gammat peratomtypepair 1 {c['gt']!r}\n"
            f"fix m7 all property/global coefficientFriction peratomtypepair 1 {b['mus']!r}\n"
            f"fix m8 all property/global coefficientRollingFriction peratomtypepair 1 "
            f"{b['mur']!r}\n")
    if floor == "wall/gran":
        wall = ("fix floor all wall/gran model hooke/stiffness tangential history "
                "primitive type 1 zplane 0.0\n")
    else:
        wall = "fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1\n"
    text = (tl.head("liggghts", "p p f") + f"read_data {BED_DATA}\n" + mats +
            liggghts_pair_lines(style) +
            f"timestep {b['dt']!r}\nneighbor {b['skin']!r} bin\n"
            "neigh_modify delay 0 every 1 check yes\n" + wall +
            f"fix grav all gravity {b['g']!r} vector 0 0 -1\nfix integrate all nve/sphere\n"
            "compute ke all ke\ncompute rke all erotate/sphere\n"
            "variable zmax equal bound(all,zmax)\n"
            "thermo_style custom step atoms c_ke c_rke v_zmax\nthermo_modify norm no flush yes\n")
    if check_dump:
        fmt = "%d " + " ".join(["%.17g"] * 11)
        return (text + "run 0\nwrite_dump all custom " + check_dump +
                " id radius mass x y z vx vy vz omegax omegay omegaz modify format "
                f"\"{fmt}\"\n")
    return text + f"thermo 100\nrun {warmup}\nthermo {steps}\nrun {steps}\n"


# ---------------------------------------------------------------------------------------------
# running and timing

def parse_log(text):
    """The last run with steps > 0 (benchlib.last_timed_run): loop and Pair seconds, atoms,
    steps, neighbors, list builds, LAMMPS's % CPU of the loop itself (NaN for LIGGGHTS), and
    the run's last thermo row (step atoms ke rke zmax)."""
    run = last_timed_run(text)
    out = {key: run[key] for key in ("loop", "steps", "atoms", "neighbors", "builds")}
    out["pair"] = run["sections"]["Pair"]
    out["ke"], out["rke"], out["zmax"] = list(run["rows"][-1].values())[2:5]
    out["warnings"] = len(re.findall(r"^WARNING", text, re.M))
    out["cpu"] = float("nan") if run["cpu"] is None else run["cpu"]
    return out


def startup_idle():
    """The idle part of LIGGGHTS's start-up (benchlib.startup_idle on this script's folder)."""
    return benchlib_startup_idle(LIGGGHTS, WORKDIR, tl.liggghts_env())


def run_config(cfg, rep, args):
    engine, style, floor = cfg
    log = RESULTS / f"liggghts_bed_{key(cfg)}_r{rep + 1}.log"
    if engine == "lammps":
        cmd = [str(LMP), "-in", str(BED_DECK), "-log", str(log), "-screen", "none", "-nocite",
               "-var", "style", style, "-var", "data", str(BED_DATA),
               "-var", "warmup", str(args.warmup), "-var", "steps", str(args.steps)]
        run_timed(cmd, RESULTS)
    else:
        WORKDIR.mkdir(parents=True, exist_ok=True)
        deck = WORKDIR / f"in.{key(cfg)}"
        deck.write_text(liggghts_bed_deck(style, floor, args.warmup, args.steps))
        cmd = [str(LIGGGHTS), "-in", str(deck), "-log", str(log), "-screen", "none"]
        cpu = run_timed(cmd, WORKDIR, tl.liggghts_env(), args.idle)
    t = parse_log(log.read_text())
    if engine == "liggghts":
        t["cpu"] = cpu
    return t


def us(t, what):
    return 1e6 * t[what] / (t["steps"] * t["atoms"])


def read_data_file(path):
    """ssdem_bed.data -> {id: {radius, mass, x, y, z, vx, vy, vz, omegax, omegay, omegaz}}"""
    lines = Path(path).read_text().splitlines()
    ia = next(k for k, ln in enumerate(lines) if ln.startswith("Atoms"))
    iv = next(k for k, ln in enumerate(lines) if ln.startswith("Velocities"))
    atoms = {}
    for ln in lines[ia + 1:iv]:
        f = ln.split()
        if len(f) < 7:
            continue
        d, rho = float(f[2]), float(f[3])
        atoms[int(f[0])] = {"radius": 0.5 * d, "mass": rho * math.pi / 6.0 * d ** 3,
                            "x": float(f[4]), "y": float(f[5]), "z": float(f[6])}
    for ln in lines[iv + 1:]:
        f = ln.split()
        if len(f) == 7:
            atoms[int(f[0])].update(zip(("vx", "vy", "vz", "omegax", "omegay", "omegaz"),
                                        map(float, f[1:])))
    return atoms


def check_read_data():
    """LIGGGHTS 3.8's read_data of LAMMPS's data file: the same atoms, radii, masses, positions,
    velocities and spins (largest relative difference of each, over atoms)."""
    WORKDIR.mkdir(parents=True, exist_ok=True)
    deck = WORKDIR / "in.check"
    deck.write_text(liggghts_bed_deck("stock_hooke", "wall/gran", 0, 0, check_dump="check.dump"))
    log = WORKDIR / "log.check"
    run_timed([str(LIGGGHTS), "-in", str(deck), "-log", str(log), "-screen", "none"],
              WORKDIR, tl.liggghts_env())
    ref, got = read_data_file(BED_DATA), pkdtest.read_atoms(WORKDIR / "check.dump")
    if sorted(ref) != sorted(got):
        sys.exit(f"LIGGGHTS read {len(got)} atoms of the data file's {len(ref)}")
    worst = {}
    for col in ("radius", "mass", "x", "y", "z", "vx", "vy", "vz", "omegax", "omegay", "omegaz"):
        scale = max(abs(a[col]) for a in ref.values()) or 1.0
        worst[col] = max(abs(ref[i][col] - got[i][col]) for i in ref) / scale
    bad = {c: v for c, v in worst.items() if not v <= 1e-14}
    if bad:
        sys.exit(f"LIGGGHTS's read_data differs from the data file: {bad}")
    version = re.search(r"LIGGGHTS \(Version ([^,)]*)", log.read_text())
    return len(ref), max(worst.values()), version.group(1) if version else "LIGGGHTS 3.8"


def settle_if_missing():
    if BED_DATA.exists():
        return False
    print(f"settling the bed once (in.bed -var style settle): {BED_DATA}", flush=True)
    cmd = [str(LMP), "-in", str(BED_DECK), "-log", str(RESULTS / "bed_settle.log"),
           "-screen", "none", "-nocite", "-var", "style", "settle", "-var", "data", str(BED_DATA)]
    run_timed(cmd, RESULTS)
    return True




def loadavg():
    try:
        return " ".join(open("/proc/loadavg").read().split()[:3])
    except OSError:
        return "n/a"


def lammps_version():
    try:
        out = subprocess.run([str(LMP), "-h"], capture_output=True, text=True).stdout
        return "LAMMPS " + out.splitlines()[1].strip().split(" - ", 1)[1]
    except (OSError, IndexError):
        return "LAMMPS"


def run_bed(args):
    configs = [c for c in CONFIGS if args.pkd_wall or c[2] != "wall/pkd"]
    best, raw = {}, {c: [] for c in configs}
    for rep in range(args.repeats):
        for cfg in configs:
            def run_and_keep():
                raw[cfg].append(run_config(cfg, rep, args))
                return raw[cfg][-1]
            t = run_on_own_core(run_and_keep, args.min_cpu,
                                lambda t: (f"  repeat {rep + 1} {cfg[0]:8s} {cfg[1]:15s} "
                                           f"{cfg[2]:9s} total {us(t, 'loop'):.4f} pair "
                                           f"{us(t, 'pair'):.4f} us/atom-step"))
            if cfg not in best or t["loop"] < best[cfg]["loop"]:
                best[cfg] = t
    return configs, best, raw


def verdict_rows(best):
    """ssdem in LIGGGHTS (floor: the stock wall/gran) over each stock LIGGGHTS variant"""
    rows = []
    for s in ("ssdem_plain", "ssdem_full"):
        for p in ("stock_hooke", "stock_hooke_cdt"):
            a, b = best[("liggghts", s, "wall/gran")], best[("liggghts", p, "wall/gran")]
            rows.append((s, p, a["pair"] / b["pair"], a["loop"] / b["loop"]))
    return rows


def write_markdown(args, configs, best, raw, info, path):
    b0 = best[configs[0]]
    L = [f"# ssdem vs stock LIGGGHTS on the dense bed "
         f"({b0['atoms']} spheres on a floor, 1 rank)", ""]
    L.append(f"Generated by `{info['command']}` on {info['date']}: {info['elapsed']:.0f} s in "
             f"all. CPU: {os.cpu_count()} cores, {cpu_name()} (shared with other jobs); load "
             f"average (1, 5, 15 min) {info['load0']} before, {info['load1']} after. Engines: "
             f"{info['liggghts']} (`bin/pkddem-liggghts`, Debian's build, Open MPI) and "
             f"{info['lammps']} (`bin/lmp`, the wheel, MPICH), 1 MPI rank each.")
    L.append("")
    L.append(f"The bed: `bench/results/ssdem_bed.data` (in.bed's `-var style settle`"
             f"{', settled by this run' if info['settled'] else ''}), read by both engines. "
             f"LIGGGHTS 3.8's `read_data` reads the LAMMPS file as it is (`Atoms # sphere` "
             f"with image flags, `Velocities` with spins): checked by this run, all "
             f"{info['check_atoms']} atoms' radii, masses, positions, velocities and spins equal "
             f"the file's (largest relative difference {info['check_diff']:.1e}).")
    L.append("")
    L.append(f"Each run: {args.warmup} untimed steps, then {args.steps} timed steps; h = 5 µs, "
             "`neighbor 1.0e-4 bin`, `neigh_modify delay 0 every 1 check yes`, gravity, "
             "`fix nve/sphere`; kn 100 N/m, kt 2/7 kn, en = et = 0.8, mus 0.5, mur = mut = 0.05 "
             "(in.bed's values; the stock LIGGGHTS pair gets in.bed's C_n, C_t as `gamman_abs`, "
             "`gammat_abs` with `absolute_damping on`, and `coefficientRollingFriction` = mur "
             "for `rolling_friction cdt`). Floor: LIGGGHTS's stock `fix wall/gran model "
             "hooke/stiffness tangential history primitive type 1 zplane 0.0` for the stock "
             "pair **and for ssdem** (LIGGGHTS accepts it beside a non-LIGGGHTS pair style: the "
             "bed rests on it as on the stock pair's floor), with mass-scaled dashpots "
             "(gamman = C_n/m_eff: the wall's C = m_i gamma, as in.bed's LAMMPS floor "
             "`wall/gran hooke/history`); the LAMMPS rows are in.bed as it is (its floor "
             "`fix wall/gran hooke/history`). The last two rows put `fix wall/pkd plane` under "
             "LIGGGHTS's ssdem instead. Times in µs per atom-step, best of "
             f"{args.repeats} (interleaved) by total; Pair is the pair style's own time, the "
             "rest (the floor, gravity, integration, ssdem's state fix, neighbor lists, "
             "communication) is total - Pair.")
    L.append("")
    L.append("| engine | pair style | floor | total | Pair | total - Pair | pairs in list | "
             "list builds | KE at end (J) | zmax at end (mm) | CPU use |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for cfg in configs:
        t = best[cfg]
        L.append(f"| {cfg[0]} | {LABELS[cfg[:2]]} | {FLOORS[(cfg[0], cfg[2])]} | "
                 f"{us(t, 'loop'):.4f} | **{us(t, 'pair'):.4f}** | "
                 f"{us(t, 'loop') - us(t, 'pair'):.4f} | {t['neighbors']} | {t['builds']} | "
                 f"{t['ke']:.3g} | {1e3 * t['zmax']:.4f} | {t['cpu']:.0f}% |")
    L.append("")
    L.append("Pairs in list: LIGGGHTS's granular list (`newton off`) holds the pairs across the "
             "periodic faces on both sides; the LAMMPS runs (in.bed's `newton on`: newton lists, "
             "ssdem's and stock's alike) hold them once. CPU use: "
             "LAMMPS's `% CPU use` of the timed loop; for LIGGGHTS (which prints none) the "
             "process's CPU time over its wall time less the idle part of its start-up "
             f"({args.idle:.2f} s, Open MPI's singleton start, measured on an empty deck). A run "
             f"below {args.min_cpu:g}% is run again, at most twice. KE at end and zmax at end: "
             "the last thermo row of the timed run (the bed at rest on its floor; the same "
             "within each engine's pair styles).")
    L.append("")
    L.append("## Against the target: \"ssdem faster than both stock LIGGGHTS variants\"")
    L.append("")
    L.append("ssdem in LIGGGHTS over stock LIGGGHTS, both on the stock wall/gran floor (< 1: "
             "ssdem faster):")
    L.append("")
    L.append("| ssdem | stock | Pair ratio | total ratio | Pair: ssdem faster? |")
    L.append("|---|---|---|---|---|")
    rows = verdict_rows(best)
    for s, p, rp, rl in rows:
        L.append(f"| {LABELS[('liggghts', s)]} | {LABELS[('liggghts', p)]} | {rp:.2f} | "
                 f"{rl:.2f} | {'yes' if rp < 1.0 else '**no**'} |")
    L.append("")
    L.append(info["verdict"])
    L.append("")
    L.append(robustness_text(configs, raw))
    L.append("")
    L.append("Peer figures measured earlier (Pair, µs per atom-step): stock hooke/stiffness + "
             "history 0.20, with rolling_friction cdt 0.29-0.32; this run: "
             f"{us(best[('liggghts', 'stock_hooke', 'wall/gran')], 'pair'):.3f} and "
             f"{us(best[('liggghts', 'stock_hooke_cdt', 'wall/gran')], 'pair'):.3f}.")
    L.append("")
    L.append("## Every repeat (µs per atom-step, total / Pair, CPU use)")
    L.append("")
    L.append("| engine | pair style | floor | runs |")
    L.append("|---|---|---|---|")
    for cfg in configs:
        runs = "; ".join(f"{us(t, 'loop'):.4f} / {us(t, 'pair'):.4f} ({t['cpu']:.0f}%)"
                         for t in raw[cfg])
        L.append(f"| {cfg[0]} | {LABELS[cfg[:2]]} | {cfg[2]} | {runs} |")
    L.append("")
    L.append("A run below the CPU-use limit and its rerun are both listed. "
             "The machine's 2 cores are shared with other jobs: repeats of one configuration "
             "differ by several % to tens of %; compare within this table, not with tables "
             "from other runs.")
    path.write_text("\n".join(L) + "\n")


def robustness_text(configs, raw):
    """Every repeat, not only the best: Pair does not depend on the floor, so ssdem's runs on
    both floors are samples of the same Pair time."""
    def pairs(engine, style):
        return [us(t, "pair") for c in configs if c[:2] == (engine, style) for t in raw[c]]
    parts = []
    for s, p in (("ssdem_plain", "stock_hooke"), ("ssdem_full", "stock_hooke_cdt"),
                 ("ssdem_plain", "stock_hooke_cdt")):
        a, b = pairs("liggghts", s), pairs("liggghts", p)
        rel = ("every ssdem run slower than every stock run" if min(a) > max(b) else
               "every ssdem run faster than every stock run" if max(a) < min(b) else
               "the runs overlap")
        parts.append(f"{LABELS[('liggghts', s)]} {min(a):.3f}-{max(a):.3f} ({len(a)} runs) vs "
                     f"{LABELS[('liggghts', p)]} {min(b):.3f}-{max(b):.3f} ({len(b)} runs): {rel}")
    return ("Over every repeat (Pair, µs per atom-step; ssdem's runs on both floors, since Pair "
            "does not depend on the floor): " + "; ".join(parts) + ".")


def verdict_text(best):
    rows = verdict_rows(best)
    r = {(s, p): (rp, rl) for s, p, rp, rl in rows}
    like = [r[("ssdem_plain", "stock_hooke")], r[("ssdem_full", "stock_hooke_cdt")]]
    strict = all(rp < 1.0 for rp, _ in r.values())
    like_ok = all(rp < 1.0 for rp, _ in like)
    tot_strict = all(rl < 1.0 for _, rl in r.values())
    return (f"**Verdict (Pair time): {'MET' if strict else 'NOT MET'}** in the strict reading "
            f"(each ssdem variant faster than both stock variants); like for like (ssdem plain "
            f"vs hooke/stiffness + history: {like[0][0]:.2f}; ssdem full vs + rolling_friction "
            f"cdt: {like[1][0]:.2f}) {'met' if like_ok else 'not met'}. On the total time the "
            f"strict reading is {'met' if tot_strict else 'not met'} (ratios "
            + ", ".join(f"{rl:.2f}" for _, rl in r.values()) + ").")


def run_dense(args):
    start = time.time()
    load0 = loadavg()
    RESULTS.mkdir(parents=True, exist_ok=True)
    settled = settle_if_missing()
    args.idle = startup_idle()
    natoms, diff, liggghts = check_read_data()
    print(f"read_data check: LIGGGHTS read {natoms} atoms as in {BED_DATA.name} "
          f"(largest relative difference {diff:.1e})", flush=True)
    configs, best, raw = run_bed(args)
    load1 = loadavg()
    print(f"\nbest of {args.repeats} (us per atom-step):")
    for cfg in configs:
        t = best[cfg]
        print(f"  {cfg[0]:8s} {cfg[1]:15s} {cfg[2]:9s} total {us(t, 'loop'):.4f} "
              f"pair {us(t, 'pair'):.4f}")
    verdict = verdict_text(best)
    print(verdict.replace("**", ""))
    cmd = ".venv/bin/python bench/liggghts_bed/run_liggghts_bench.py"
    opts = [f"--steps {args.steps}" if args.steps != 1000 else "",
            f"--warmup {args.warmup}" if args.warmup != 100 else "",
            f"--repeats {args.repeats}" if args.repeats != 3 else "",
            "--no-pkd-wall" if not args.pkd_wall else ""]
    cmd = " ".join([cmd] + [o for o in opts if o])
    info = {"command": cmd, "date": time.strftime("%Y-%m-%d %H:%M %Z"), "load0": load0,
            "load1": load1, "elapsed": time.time() - start, "liggghts": liggghts,
            "lammps": lammps_version(), "settled": settled, "check_atoms": natoms,
            "check_diff": diff, "verdict": verdict}
    out = RESULTS / "liggghts_bed.md"
    write_markdown(args, configs, best, raw, info, out)
    print(f"wrote {out.relative_to(ROOT)} ({info['elapsed']:.0f} s in all)")


# ---------------------------------------------------------------------------------------------
# the first, small case (--small): a periodic 2048-atom block without a floor or gravity

KN, EN, ET, MUS, MUR, MUT = 100.0, 0.8, 0.8, 0.5, 0.05, 0.05
KT = 2.0 / 7.0 * KN
RHO, D0 = 2500.0, 1.0e-3
DT = 5.0e-6


def small_bed_data(n, nz, seed=4928459):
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


def small_pair_lines(style):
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


def small_deck(engine, style, warmup, steps):
    return (tl.head(engine) + "read_data bed.data\n" + small_pair_lines(style) +
            f"timestep {DT!r}\nneighbor 1.0e-4 bin\nneigh_modify delay 0 every 1 check yes\n"
            f"fix 1 all nve/sphere\nthermo {steps}\nrun {warmup}\nrun {steps}\n")


def small_timed(workdir, log):
    text = (workdir / log).read_text()
    run = last_timed_run(text)
    return 1e6 * run["loop"] / (run["steps"] * run["atoms"])


def run_small(args):
    data, natoms = small_bed_data(args.n, args.nz)
    files = {"bed.data": data}
    rows = []
    for engine, style in (("liggghts", "stock_hooke"), ("liggghts", "stock_hooke_cdt"),
                          ("liggghts", "ssdem_plain"), ("liggghts", "ssdem_full"),
                          ("lammps", "ssdem_plain"), ("lammps", "ssdem_full")):
        text = small_deck(engine, style, args.warmup, args.steps)
        name = f"bench_{style}"
        if engine == "liggghts":
            wd = tl.run_liggghts(text, name, files=files)
            t_us = small_timed(wd, "log.liggghts")
        else:
            wd = pkdtest.run(text, f"liggghts_{name}", files=files).workdir
            t_us = small_timed(wd, "log.lammps")
        rows.append((engine, style, t_us))
        print(f"{engine:9s} {style:16s} {t_us:.3f} us/atom-step", flush=True)
    out = ROOT / "bench" / "results" / "liggghts_bed_small.md"
    lines = [f"# Small periodic bed, {natoms} atoms, 1 rank, {args.steps} timed steps "
             "(bench/liggghts_bed/run_liggghts_bench.py --small)", "",
             "| engine | pair style | us per atom-step |", "| --- | --- | --- |"]
    names = {"stock_hooke": "gran model hooke/stiffness tangential history",
             "stock_hooke_cdt": "... + rolling_friction cdt",
             "ssdem_plain": "ssdem (en, et, mus)", "ssdem_full": "ssdem (+ mur, mut)"}
    lines += [f"| {e} | {names[s]} | {u:.3f} |" for e, s, u in rows]
    lines += ["", "One run each, on whatever machine ran the script (a shared 2-core one gives "
              "differences of tens of % between repeats): compare within a table, not across."]
    out.write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=None,
                    help="timed steps per run (1000; --small: 300)")
    ap.add_argument("--warmup", type=int, default=100, help="untimed steps first")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats; best is kept")
    ap.add_argument("--min-cpu", type=float, default=90.0,
                    help="a run below this %% CPU use is run again, at most twice")
    ap.add_argument("--no-pkd-wall", dest="pkd_wall", action="store_false",
                    help="leave out the supplementary LIGGGHTS ssdem runs on fix wall/pkd")
    ap.add_argument("--small", action="store_true",
                    help="the first benchmark instead: a periodic NX x NX x NZ block, one run "
                         "each, no floor (writes bench/results/liggghts_bed_small.md)")
    ap.add_argument("--n", type=int, default=20, help="--small: NX")
    ap.add_argument("--nz", type=int, default=10, help="--small: NZ")
    args = ap.parse_args()
    if args.small:
        args.steps = 300 if args.steps is None else args.steps
        run_small(args)
    else:
        args.steps = 1000 if args.steps is None else args.steps
        run_dense(args)


if __name__ == "__main__":
    main()
