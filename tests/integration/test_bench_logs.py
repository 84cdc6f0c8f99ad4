"""bench/benchlib.log_runs, the one reader of LAMMPS and LIGGGHTS logs that every benchmark, the
accuracy reports and the examples' drivers take their times from: each run's steps, atoms, loop
time, % CPU, breakdown sections, list counts and thermo rows, read from a log LAMMPS writes here
and from a LIGGGHTS 3.8 log's breakdown."""

import sys

import pkdtest

sys.path.insert(0, str(pkdtest.ROOT / "bench"))
import benchlib  # noqa: E402

# two runs and a "run 0" between them, as the hopper's deck has; units si print no
# "Performance" line, units lj do, and the reader must take both
DECK = """units {units}
atom_style atomic
lattice sc 1.0
region box block 0 6 0 6 0 6
create_box 1 box
create_atoms 1 box
mass 1 1.0
velocity all create 1.0 4928 loop geom
pair_style lj/cut 2.5
pair_coeff 1 1 1.0 1.0
neighbor 0.3 bin
neigh_modify every 1 delay 0 check yes
timestep {dt}
fix 1 all nve
thermo_style custom step atoms ke
thermo 10
run 30
run 0 post no
thermo 25
run 50
"""

# a breakdown of 2 ranks, whose min, avg and max columns differ (LAMMPS 22Jul2025)
LAMMPS_2_RANKS = """Loop time of 0.566209 on 2 procs for 300 steps with 877 atoms

Performance: 457781.659 tau/day, 529.840 timesteps/s, 464.670 katom-step/s
93.6% CPU use with 2 MPI tasks x 1 OpenMP threads

MPI task timing breakdown:
Section |  min time  |  avg time  |  max time  |%varavg| %total
---------------------------------------------------------------
Pair    | 0          | 0          | 0          |   0.0 |  0.00
Neigh   | 0.00024015 | 0.00024154 | 0.00024293 |   0.0 |  0.04
Comm    | 0.048311   | 0.048343   | 0.048376   |   0.0 |  8.54
Output  | 0.00013782 | 0.0001722  | 0.00020658 |   0.0 |  0.03
Modify  | 0.51175    | 0.5124     | 0.51304    |   0.1 | 90.50
Other   |            | 0.005055   |            |       |  0.89

Nlocal:          438.5 ave         456 max         421 min
Total # of neighbors = 0
Neighbor list builds = 143
Dangerous builds = 0
"""

LIGGGHTS_LOG = """    Step    Atoms         KinEng            CPU 
     200      100  1.5000412e-06              0 
     400      100  1.3405461e-07    0.015700642 
Loop time of 0.0158496 on 2 procs for 200 steps with 100 atoms, finish time Mon Dec 21 2026


Pair  time (%) = 0.00582168 (36.7309)
Neigh time (%) = 0 (0)
Comm  time (%) = 0.00568861 (35.8913)
Outpt time (%) = 4.1468e-05 (0.261635)
Other time (%) = 0.0042978 (27.1162)

Nlocal:    50 ave 52 max 48 min
Total # of neighbors = 401
Ave neighs/atom = 4.01
Neighbor list builds = 0
Dangerous builds = 0
"""


def lammps_log(units, dt):
    r = pkdtest.run(DECK.format(units=units, dt=dt), f"bench_logs_{units}", timeout=120)
    return (r.workdir / "log.lammps").read_text()


def reads_every_run_of_a_lammps_log():
    notes = []
    for units, dt in (("lj", 0.002), ("si", 1e-3)):
        text = lammps_log(units, dt)
        runs = benchlib.log_runs(text)
        assert [r["steps"] for r in runs] == [30, 0, 50], [r["steps"] for r in runs]
        for run in runs:
            assert run["atoms"] == 216 and run["ranks"] == 1, run
        first, setup, last = runs
        # the thermo rows are the run's own: steps 0..30 by 10, then multiples of 25 and the end
        assert [row["Step"] for row in first["rows"]] == [0, 10, 20, 30], first["rows"]
        assert [row["Step"] for row in last["rows"]] == [30, 50, 75, 80], last["rows"]
        assert all(row["Atoms"] == 216 for row in last["rows"])
        # LAMMPS prints no CPU use for a run of no steps; its breakdown's sections add up to
        # its loop time (each is printed to 4 or more digits; Other takes what the rest leave)
        assert setup["cpu"] is None, setup
        for run in (first, last):
            assert 0.0 < run["cpu"] <= 100.0 * 1.01, run
            assert set(run["sections"]) == {"Pair", "Neigh", "Comm", "Output", "Modify",
                                            "Other"}, run["sections"]
            total = sum(run["sections"].values())
            assert abs(total - run["loop"]) <= 2e-3 * run["loop"] + 1e-6, (total, run["loop"])
            assert run["builds"] is not None and run["neighbors"] > 0, run
        flat = benchlib.loop_breakdown(text)
        assert flat["steps"] == 50 and flat["pair"] == last["sections"]["Pair"], flat
        assert flat["other"] == last["sections"]["Other"], flat
        notes.append(f"{units}: Pair {last['sections']['Pair']:.2g} s of {last['loop']:.2g} s")
    return "; ".join(notes)


def reads_the_avg_column_of_several_ranks():
    (run,) = benchlib.log_runs(LAMMPS_2_RANKS)
    assert (run["loop"], run["ranks"], run["steps"], run["atoms"], run["cpu"]) == \
        (0.566209, 2, 300, 877, 93.6), run
    assert run["sections"] == {"Pair": 0.0, "Neigh": 0.00024154, "Comm": 0.048343,
                               "Output": 0.0001722, "Modify": 0.5124, "Other": 0.005055}, \
        run["sections"]
    assert (run["neighbors"], run["builds"], run["dangerous"]) == (0, 143, 0), run
    return "avg of min | avg | max; Other's only column"


def reads_a_liggghts_breakdown():
    (run,) = benchlib.log_runs(LIGGGHTS_LOG)
    assert (run["loop"], run["ranks"], run["steps"], run["atoms"]) == (0.0158496, 2, 200, 100)
    assert run["cpu"] is None, run                   # LIGGGHTS 3.8 prints none
    assert run["sections"] == {"Pair": 0.00582168, "Neigh": 0.0, "Comm": 0.00568861,
                               "Outpt": 4.1468e-05, "Other": 0.0042978}, run["sections"]
    assert (run["neighbors"], run["builds"], run["dangerous"]) == (401, 0, 0), run
    assert [row["Step"] for row in run["rows"]] == [200, 400], run["rows"]
    return "sections, counts and rows"


def no_timed_run_is_an_error():
    try:
        benchlib.loop_breakdown("Loop time of 1e-06 on 1 procs for 0 steps with 8 atoms\n")
    except ValueError as e:
        return f"ValueError: {e}"
    raise AssertionError("a log with only a run 0 gave a breakdown")


if __name__ == "__main__":
    pkdtest.main([reads_every_run_of_a_lammps_log, reads_the_avg_column_of_several_ranks,
                  reads_a_liggghts_breakdown, no_timed_run_is_an_error])
