"""The hopper's analysis, on made-up data with known answers: Beverloo's fit recovers the C and k
it was given, S12's flow rates fit to the numbers the README quotes, the steady-rate window
reads the slope of a flow file, run_s12_trends.py's verdicts say PASS, FAIL and WITHIN
SCATTER where they should and its cases share the beds they should, and run_beverloo_wide.py's
hopper meets Mankoc's conditions and reads its bed's height. And in.hopper, run tiny (a few seconds), hands the drivers'
variables to its commands, and names the settled bed by them."""

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

import pkdtest

sys.path.insert(0, str(pkdtest.ROOT / "examples" / "hopper"))
import run_beverloo as rb  # noqa: E402
import run_s12_trends as trends  # noqa: E402
import run_beverloo_wide as wide  # noqa: E402

# fill-to-fill offsets: three fills scattered by +-1 unit of the sweep's noise
SPREAD = np.array([1.0, -1.0, 0.0])


def beverloo_fit_recovers_c_and_k():
    D = np.array([4.0, 5.0, 6.0, 7.0, 8.0]) * rb.d
    C, k, sC, sk = rb.fit_beverloo(D, rb.beverloo(D, 0.58, 1.7))
    assert abs(C - 0.58) < 1e-9 and abs(k - 1.7) < 1e-9, (C, k)
    assert sC < 1e-9 and sk < 1e-9, (sC, sk)
    return f"C = {C:.6f}, k = {k:.6f}"


def s12_flow_rates_fit():
    # the README and run_beverloo quote C = 0.435 and k = 2.58 (grain density) for S12's five W,
    # and a bulk density of about 610-620 kg/m^3 for S12's own C = 0.697
    assert abs(rb.S12_C - 0.435) < 0.001 and abs(rb.S12_K - 2.58) < 0.005, (rb.S12_C, rb.S12_K)
    bulk = rb.S12_C * rb.rho / rb.S12_RECORDED_C
    assert 600 < bulk < 630, bulk
    fit = rb.beverloo(rb.S12_D, rb.S12_C, rb.S12_K)
    assert np.max(np.abs(fit / rb.S12_W - 1)) < 0.003, fit / rb.S12_W
    return f"C = {rb.S12_C:.4f}, k = {rb.S12_K:.3f}, bulk density {bulk:.0f} kg/m^3"


def steady_rate_reads_the_slope():
    # 1000 grains: a start-up until 0.3 s, then 2.5 kg/s; the window ends at half the grains
    with tempfile.TemporaryDirectory() as tmp:
        D = 0.1
        t = np.arange(0, 3, 0.01)
        m = np.where(t < 0.3, 0.5 * t * t / 0.3 * 2.5, 2.5 * (t - 0.15))
        n = np.floor(m / rb.GRAIN_MASS)
        np.savetxt(Path(tmp) / f"flow.D{D:.4f}.dat", np.column_stack([t, m, n]))
        (Path(tmp) / f"log.D{D:.4f}").write_text(
            "discharge D = 0.1: 500 of 1000 grains out in 3.0 s\nTotal wall time: 0:00:01\n")
        W, dW, t0, t1, _, n0 = rb.steady_rate(D, out=tmp)
        assert n0 == 1000 and abs(W - 2.5) < 1e-9 and t0 > 0.3, (W, t0, n0)
        assert n[(t >= t0) & (t <= t1)].max() < 500, t1
    return f"W = {W:.6f} kg/s over {t0:.2f}-{t1:.2f} s"


def table(values, w_of_value, noise):
    """W[value][seed]: the fills' offsets differ from value to value, as independent fills do."""
    return {v: {s: w_of_value(v) * (1 + noise * e)
                for s, e in zip(trends.SEEDS, np.roll(SPREAD, i))}
            for i, v in enumerate(values)}


def trend_verdicts():
    got = {}
    g_values = trends.SWEEPS["g"][1]
    got["g 0.55"] = trends.judge("g", table(g_values, lambda g: 3.0 * g ** 0.55, 0.01))[0]
    got["g 0.30"] = trends.judge("g", table(g_values, lambda g: 3.0 * g ** 0.30, 0.01))[0]
    mus = trends.SWEEPS["mus"][1]
    got["mus falls"] = trends.judge("mus", table(mus, lambda m: 3.0 - m, 0.01))[0]
    got["mus rises"] = trends.judge("mus", table(mus, lambda m: 3.0 + m, 0.01))[0]
    got["mus flat"] = trends.judge("mus", table(mus, lambda m: 3.0, 0.05))[0]
    got["mur falls"] = trends.judge("mur", table([0.0, 0.5], lambda m: 3.0 - m, 0.01))[0]
    en = trends.SWEEPS["en"][1]
    got["en flat"] = trends.judge("en", table(en, lambda e: 3.0 * (1 + 0.01 * e), 0.005))[0]
    got["en +20%"] = trends.judge("en", table(en, lambda e: 3.0 * (1.2 if e == 0.5 else 1),
                                              0.005))[0]
    got["en +6% noisy"] = trends.judge("en", table(en, lambda e: 3.0 * (1.06 if e == 0.5 else 1),
                                                   0.05))[0]
    # W = sqrt(g) F(kn / g) (the deck's scaling), F falling 2% from kn to 4 kn: the scaling
    # holds and predicts g's exponent 1/2 - ln(0.98) / ln 4; a g sweep of 0.55 with that kn
    # sweep breaks it
    kn_values = trends.SWEEPS["kn"][1]
    def scaled(g, kn):
        return 3.0 * np.sqrt(g / trends.G) * 0.98 ** (np.log(kn / trends.BASE["kn"] * trends.G / g)
                                                      / np.log(4))
    kn_table = table(kn_values, lambda kn: scaled(trends.G, kn), 0.002)
    consistent = trends.judge("kn", kn_table, {"g": table(g_values, lambda g: scaled(g, 2e4),
                                                          0.002)})
    got["kn scaled"] = consistent[0]
    predicted = float(consistent[1].split("predicts, 1/2 - ln(W(kn 80000) / W(kn 20000)) / ln 4 = ")
                      [1].split()[0])
    assert abs(predicted - (0.5 - np.log(0.98) / np.log(4))) < 0.003, consistent[1]
    got["kn against g^0.55"] = trends.judge(
        "kn", kn_table, {"g": table(g_values, lambda g: 3.0 * (g / trends.G) ** 0.55, 0.002)})[0]
    # the same test at S12's kn judges against the g sweep at that kn (gkn), not the g sweep's
    s12_kn = trends.SWEEPS["knS12"][1]
    s12_table = table(s12_kn, lambda kn: scaled(trends.G, kn), 0.002)
    got["knS12 scaled"] = trends.judge(
        "knS12", s12_table, {"gkn": table(g_values, lambda g: scaled(g, trends.S12_KN), 0.002),
                             "g": table(g_values, lambda g: scaled(g, 2e4), 0.002)})[0]
    got["knS12 against the g sweep"] = trends.judge(
        "knS12", s12_table, {"g": table(g_values, lambda g: scaled(g, 2e4), 0.002)})[0]
    want = {"kn scaled": "PASS", "kn against g^0.55": "FAIL", "knS12 scaled": "PASS",
            "knS12 against the g sweep": "NOT RUN", "g 0.55": "PASS", "g 0.30": "FAIL", "mus falls": "PASS", "mus rises": "FAIL",
            "mus flat": "WITHIN SCATTER", "mur falls": "PASS", "en flat": "PASS",
            "en +20%": "FAIL", "en +6% noisy": "WITHIN SCATTER"}
    assert got == want, {k: (got[k], want[k]) for k in want if got[k] != want[k]}
    assert trends.judge("mur", {0.0: {4821: 1.0}, 0.5: {4821: 0.9}})[0] == "NOT RUN"
    return ", ".join(f"{k}: {v}" for k, v in got.items())


def trend_cases_share_beds():
    """The h and gbed cases discharge the base case's bed (with their own step or g); every
    other case fills its own, and the driver runs the fills first."""
    cases = trends.all_cases(list(trends.SWEEPS))
    order = list(cases)
    for name, (params, seed) in cases.items():
        bed = trends.bed_name(params, seed)
        shares = params["hfac"] != trends.BASE["hfac"] or params["gfill"] != 0
        assert trends.fills_own_bed(name, params, seed) != shares, name
        if shares:
            assert bed == f"base.s{seed}.restart", (name, bed)
            assert order.index(name) > order.index(f"base.s{seed}"), name
        variables = trends.deck_variables(params, seed)
        assert float(variables["g"]) == params["g"], name
    low = cases["g2.4525.gfill9.81.s4821"][0]
    assert trends.deck_variables(low, 4821)["tdis"] == "6", trends.deck_variables(low, 4821)
    assert "g2.4525.s4821" in cases and trends.fills_own_bed("g2.4525.s4821",
                                                             *cases["g2.4525.s4821"])
    # the g sweep at S12's kn: S12's kt/kn, its own beds, and its g = 9.81 case the kn sweep's
    stiff_low = cases["g2.4525.kn80000.kt22900.s4821"][0]
    assert (stiff_low["kn"], stiff_low["kt"], stiff_low["g"]) == (8e4, 2.29e4, trends.G / 4)
    assert trends.case_name(trends.case_parameters("gkn", trends.G), 4821) == \
        trends.case_name(trends.case_parameters("kn", 4 * trends.BASE["kn"]), 4821) == \
        trends.case_name(trends.case_parameters("knS12", trends.S12_KN), 4821)
    stiffest = trends.case_parameters("knS12", 4 * trends.S12_KN)
    assert (stiffest["kn"], stiffest["kt"], stiffest["g"]) == (3.2e5, 4 * 2.29e4, trends.G)
    return f"{len(cases)} cases, {sum(not trends.fills_own_bed(n, *c) for n, c in cases.items())} " \
           "on the base beds"


def wide_hopper_meets_mankoc():
    """run_beverloo_wide's hopper meets Mankoc et al.'s width conditions for its largest hole,
    reads the settled bed's top from the log, and measures C's and k's move as a fraction of
    the way from the default hopper's values to S12's."""
    width, largest = 2 * wide.RD, max(wide.RATIOS)
    assert width > largest + 30 and width > 2.5 * largest, (width, largest)
    folder = pkdtest.WORK / "hopper_wide_log"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "log.D0.1200").write_text(
        "   Step          Time         Atoms         c_ke          c_ztop       f_floor[3]\n"
        "     67872   2.3000304          80580   0.003643173    0.95393045    -2892.6345\n"
        "Loop time of 2.04205e-05 on 2 procs for 0 steps with 80580 atoms\n")
    top = wide.bed_height(str(folder), 0.12)
    assert abs(top - 0.95393045 / rb.d) < 1e-9, top
    assert wide.toward_s12(wide.DEFAULT_C, wide.DEFAULT_C, rb.S12_C) == 0.0
    assert abs(wide.toward_s12(rb.S12_K, wide.DEFAULT_K, rb.S12_K) - 1.0) < 1e-12
    half = 0.5 * (wide.DEFAULT_C + rb.S12_C)
    assert abs(wide.toward_s12(half, wide.DEFAULT_C, rb.S12_C) - 0.5) < 1e-12
    return f"width {width} d, bed top {top:.2f} d"


def deck_takes_its_variables():
    work = pkdtest.WORK / "hopper_deck_variables"
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    shutil.copy(pkdtest.ROOT / "examples" / "hopper" / "in.hopper", work)
    given = {"Rd": 3, "Hd": 6, "D": 0.06, "tdis": 0.01, "traj_frames": 0, "kn": 3e4, "kt": 5000,
             "en": 0.7, "et": 0.9, "mus": 0.37, "mur": 0.1, "mut": 0.2, "g": 4.905, "hfac": 45,
             "tdrag": 0.05}
    cmd = pkdtest.lmp_command(["-in", "in.hopper", "-log", "log.lammps", "-screen", "none"])
    for name, value in given.items():
        cmd += ["-var", name, str(value)]
    proc = subprocess.run(cmd, cwd=work, env=pkdtest.env(), capture_output=True, text=True,
                          timeout=300)
    log = (work / "log.lammps").read_text()
    assert proc.returncode == 0, log[-2000:]
    coeffs = re.findall(r"^pair_coeff\s+\* \* (kn .*)$", log, re.M)
    want = ["kn", "30000.0", "en", "0.7", "et", "0.9", "mus", "0.37", "mur", "0.1", "mut", "0.2",
            "kt", "5000"]
    assert coeffs and coeffs[-1].split() == want, coeffs
    assert re.search(r"^fix\s+grav all gravity 4.905 vector 0 0 -1$", log, re.M), "gravity"
    # the settling's drag scales with sqrt(g) and its stages with 1/sqrt(g) (g/2 here)
    assert re.search(r"^fix\s+drag all viscous 0.10606", log, re.M), "drag"
    steps = [int(x) for x in re.findall(r"^run\s+(\d+)$", log, re.M)]
    tau = rb.contact_time(3e4)
    fill_dt, discharge_dt = tau / 30, tau / 45
    assert steps[0] == int(np.ceil(0.05 * np.sqrt(2) / fill_dt)), steps
    assert steps[-1] == int(np.ceil(0.01 / discharge_dt)), (steps, 0.01 / discharge_dt)
    beds = [p.name for p in work.glob("settled.*.restart")]
    assert beds == ["settled.4821.R3.H6.kn30000.0.kt5000.en0.7.et0.9.mus0.37.mur0.1.mut0.2"
                    ".g4.905.restart"], beds
    return f"pair_coeff * * {coeffs[-1]}; fill {steps[0]} + {steps[1]} steps, discharge {steps[-1]}"


if __name__ == "__main__":
    pkdtest.main([beverloo_fit_recovers_c_and_k, s12_flow_rates_fit, steady_rate_reads_the_slope,
                  trend_cases_share_beds, wide_hopper_meets_mankoc,
                  trend_verdicts, deck_takes_its_variables])
