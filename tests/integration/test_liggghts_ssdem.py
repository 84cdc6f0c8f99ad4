"""pair_style ssdem in LIGGGHTS 3.8 (the pkddem-liggghts launcher) against the LAMMPS plugin
and against LIGGGHTS's own granular pair style, on the block of liggghts_engine.py:
1. Forces and torques at `run 0`, LAMMPS vs LIGGGHTS, for each kernel variant (elastic only;
   damping + friction; all terms): equal to 1e-12 of the largest force (torque). The two engines
   run the same core kernel on the same pairs; only the order in which each atom's contacts are
   summed differs (the engines build their neighbor lists differently): round-off, ~1e-16.
2. The trajectory over a short run with every term (springs, dashpots, friction, rolling and
   twisting friction, neighbor rebuilds that carry the contact history): LAMMPS vs LIGGGHTS.
3. LIGGGHTS on 1 and 2 Open MPI ranks: the same trajectory (atoms migrate, ghosts carry the
   predicted velocities, histories travel).
4. Restart round trip in LIGGGHTS: run, write_restart, run on; against read_restart and the
   same run: the same end state (history and velocity records come back from the file).
5. LIGGGHTS's stock `pair_style gran model hooke/stiffness tangential history` at `run 0` on the
   block with zero spins and equal radii, with the dashpots given as absolute coefficients
   C_n, C_t (absolute_damping on), and a step short enough that no contact began within it
   (ssdem's dashpot weighting of a contact's first step is not in stock): ssdem's forces and
   torques equal stock's to 1e-10 (both are k x + C u_n normal, C_t u_t tangential on an empty
   spring, with the lever arm to the contact point).
The shared block, engines and skip: liggghts_engine.py.
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import liggghts_engine  # noqa: E402
from liggghts_engine import (  # noqa: E402
    DENSITY, DT, EN, ET, FORCE, KN, KT, MUS, NX, NY, NZ, TORQUE, VARIANTS, block_data,
    dump_line, head, max_rel_diff, moved, read_dump, run_lammps, run_liggghts, ssdem_deck,
    ssdem_lines, trajectory_error)

# ---------------------------------------------------------------------------------------------
# 1: run 0, LAMMPS vs LIGGGHTS


def test_run0_same_forces_as_lammps():
    files = {"data.block": block_data()}
    notes = []
    for name, terms in VARIANTS.items():
        lam = read_dump(run_lammps(ssdem_deck("lammps", terms, 0), f"run0_{name}", files) /
                        "atoms.dump")
        lig = read_dump(run_liggghts(ssdem_deck("liggghts", terms, 0), f"run0_{name}", files=files)
                        / "atoms.dump")
        assert sorted(lam) == sorted(lig) and len(lam) == NX * NY * NZ
        ef, fscale = max_rel_diff(lam, lig, FORCE)
        et, tscale = max_rel_diff(lam, lig, TORQUE)
        assert fscale > 0 and (tscale > 0 or terms == ())
        if not ef <= 1e-12:
            raise AssertionError(f"{name}: run-0 forces LAMMPS vs LIGGGHTS differ by {ef:.3g}")
        if tscale > 0 and not et <= 1e-12:
            raise AssertionError(f"{name}: run-0 torques LAMMPS vs LIGGGHTS differ by {et:.3g}")
        notes.append(f"{name} F {ef:.1e} T {et:.1e}")
    return "; ".join(notes)


# ---------------------------------------------------------------------------------------------
# 2 + 3: trajectories

STEPS = 600    # 12 contact times: contacts open and close, atoms cross the skin (the lists are
               # rebuilt, carrying the history), rolling and twisting friction act (age > tau)


_TRAJ = {}


def liggghts_trajectory(nprocs):
    if nprocs not in _TRAJ:
        files = {"data.block": block_data()}
        deck = ssdem_deck("liggghts", VARIANTS["all"], STEPS)
        _TRAJ[nprocs] = read_dump(run_liggghts(deck, f"traj_np{nprocs}", nprocs, files) /
                                  "atoms.dump")
    return _TRAJ[nprocs]


def test_short_run_same_trajectory_as_lammps():
    files = {"data.block": block_data()}
    lam = read_dump(run_lammps(ssdem_deck("lammps", VARIANTS["all"], STEPS), "traj", files) /
                    "atoms.dump")
    lig = liggghts_trajectory(1)
    start = read_dump(run_lammps(ssdem_deck("lammps", VARIANTS["all"], 0), "traj0", files) /
                      "atoms.dump")
    change = moved(start, lam)
    assert change > 0.1, f"the run barely changed the state ({change:.3g}): not a test"
    # Round-off of the different summation orders (~1e-16) grows through the dense bed's
    # collisions; over 600 steps it stays many decades below any modelling difference (a
    # missing term or a wrong history changes velocities by > 1e-3 here).
    err, note = trajectory_error(lam, lig)
    if not err <= 1e-8:
        raise AssertionError(f"LAMMPS vs LIGGGHTS after {STEPS} steps: {note}")
    return f"{STEPS} steps (velocities changed by {change:.2f} of their scale): {note}"


def test_one_vs_two_ranks():
    one, two = liggghts_trajectory(1), liggghts_trajectory(2)
    err, note = trajectory_error(one, two)
    if not err <= 1e-8:
        raise AssertionError(f"LIGGGHTS 1 vs 2 ranks after {STEPS} steps: {note}")
    return f"1 vs 2 Open MPI ranks: {note}"


# ---------------------------------------------------------------------------------------------
# 4: restart round trip


def test_restart_round_trip():
    files = {"data.block": block_data()}
    n1, n2 = 200, 200
    straight = (head("liggghts") + "read_data data.block\n" + ssdem_lines(VARIANTS["all"]) +
                f"timestep {DT!r}\nneighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
                f"fix 1 all nve/sphere\nrun {n1}\nwrite_restart state.restart\n"
                "write_data state.data\n"
                f"run {n2}\n" +
                dump_line("atoms.dump"))
    wd = run_liggghts(straight, "restart_a", 2, files)
    a = read_dump(wd / "atoms.dump")
    restarted = ("newton off\nread_restart ../restart_a/state.restart\n"
                 "communicate single vel yes\n"
                 f"neighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
                 f"timestep {DT!r}\nfix 1 all nve/sphere\nrun {n2}\n" + dump_line("atoms.dump"))
    b = read_dump(run_liggghts(restarted, "restart_b", 2) / "atoms.dump")
    err, note = trajectory_error(a, b)
    # the same ranks, the same atoms in the same order: the same arithmetic up to the
    # order of atoms after the restart's re-read (round-off only)
    if not err <= 1e-10:
        raise AssertionError(f"run on vs restarted run: {note}")
    # and without the history and velocity records (a fresh start from write_data's positions
    # and velocities) the end state is measurably different: the check above does see them
    fresh = (head("liggghts") + "read_data ../restart_a/state.data\n" +
             ssdem_lines(VARIANTS["all"]) +
             f"neighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
             f"timestep {DT!r}\nfix 1 all nve/sphere\nrun {n2}\n" + dump_line("atoms.dump"))
    c = read_dump(run_liggghts(fresh, "restart_c", 2) / "atoms.dump")
    err_fresh, _ = trajectory_error(a, c)
    assert err_fresh > 1e3 * max(err, 1e-15), \
        f"a restart without history ends {err_fresh:.3g} from the straight run: not a test"
    return f"run on vs restarted (2 ranks): {note}; without history {err_fresh:.1e}"


# ---------------------------------------------------------------------------------------------
# 5: against LIGGGHTS's stock gran model hooke/stiffness tangential history

MUS_HIGH = 1.0e3    # the Coulomb limit is never reached at run 0
# ssdem weights a dashpot by the part of the step spent in contact where a contact began within
# the last drift (overlap < |u_n| h); stock does not. With h = DT/10 no contact of the block is
# that young, and the two laws are the same expression.
DT_STOCK = DT / 10.0


def stock_deck(meff):
    zn = pkdtest.damping_ratio(EN)
    zt = pkdtest.damping_ratio(ET)
    cn = 2.0 * zn * math.sqrt(KN * meff)
    ct = 2.0 * zt * math.sqrt(KT * meff)
    return (head("liggghts") + "read_data data.block\n"
            f"fix m1 all property/global kn peratomtypepair 1 {KN!r}\n"
            f"fix m2 all property/global kt peratomtypepair 1 {KT!r}\n"
            f"fix m3 all property/global gamman_abs peratomtypepair 1 {cn!r}\n"
            f"fix m4 all property/global gammat_abs peratomtypepair 1 {ct!r}\n"
            f"fix m5 all property/global coefficientFriction peratomtypepair 1 {MUS_HIGH!r}\n"
            "pair_style gran model hooke/stiffness tangential history absolute_damping on\n"
            "pair_coeff * *\n"
            f"timestep {DT_STOCK!r}\nfix 1 all nve/sphere\nrun 0\n" + dump_line("atoms.dump"))


def test_stock_hooke_stiffness_agreement():
    files = {"data.block": block_data(polydisperse=False, spins=False)}
    d = 1.0e-3
    meff = DENSITY * math.pi / 6.0 * d ** 3 / 2.0
    stock = read_dump(run_liggghts(stock_deck(meff), "stock_hooke", files=files) / "atoms.dump")
    deck = ssdem_deck("liggghts", ("damping", "friction"), 0).replace(
        f"mus {MUS!r}", f"mus {MUS_HIGH!r}").replace(f"timestep {DT!r}", f"timestep {DT_STOCK!r}")
    ours = read_dump(run_liggghts(deck, "stock_ssdem", files=files) / "atoms.dump")
    ef, fscale = max_rel_diff(stock, ours, FORCE)
    if not ef <= 1e-10:
        raise AssertionError(f"run-0 forces ssdem vs stock hooke/stiffness: {ef:.3g} of the force "
                             f"scale {fscale:.3g}")
    # torques: LIGGGHTS's lever arm is the distance to the contact point, R - overlap/2, which
    # is S12's l_p for equal radii (stock LAMMPS's gran/hooke/history uses R instead)
    et, tscale = max_rel_diff(stock, ours, TORQUE)
    assert tscale > 0
    if not et <= 1e-10:
        raise AssertionError(f"run-0 torques ssdem vs stock hooke/stiffness: {et:.3g}")
    return f"forces {ef:.1e} of |F|max, torques {et:.1e} of |T|max"


if __name__ == "__main__":
    liggghts_engine.main([test_run0_same_forces_as_lammps,
                          test_short_run_same_trajectory_as_lammps, test_one_vs_two_ranks,
                          test_restart_round_trip, test_stock_hooke_stiffness_agreement])
