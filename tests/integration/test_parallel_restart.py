"""pair_style ssdem: rank-count invariance and the restart round trip.

The system: a dense, frictional packing of 288 spheres in a periodic box (a simple cubic block
squeezed to 3% overlap of the diameter, randomly displaced, so every sphere has about six
loaded contacts), drifting along x at speed 1 and sheared (vx varies with z), with damping so
that it relaxes while it flows. On two ranks the box is split in x: the drift carries about a
quarter of the spheres, each still in contact with about six others, across a rank boundary.
Contacts are mostly stuck (|F_t| < mu_s |F_N|), so the tangential springs, kept in contact
history, shape the trajectory: a run that lost them (on migration, on restart) is far off.

Checks
1. 1 rank vs 2 ranks, newton on and off: final positions agree to round-off grown over the run.
2. The same comparison is sensitive to history: resetting the history once midway, or running
   without friction, changes the final positions by orders of magnitude more than 1 vs 2 ranks.
3. Restart round trip on 1 and 2 ranks: run 2N, vs run N + write_restart + a new process that
   does read_restart + run N: same final positions and velocities; also from the file the
   restart command writes at step N of the 2N-step run.
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

SPACING = 0.97           # diameter 1: 3% overlap along the lattice axes
NX, NY, NZ = 8, 6, 6     # 288 spheres
DT = 1.0e-4              # tau = pi sqrt(m_eff/kn) / sqrt(1-zeta^2) = 0.0133: h = tau/130
N_STEPS = 4000           # t = 0.4: each sphere drifts 0.4 in x

HEAD = """\
units lj
atom_style sphere
atom_modify map array
boundary p p p
newton {newton}
processors * 1 1
comm_modify vel yes
"""

BUILD = """\
lattice sc $(1.0/{spacing}^3)
region box block 0 {nx} 0 {ny} 0 {nz}
create_box 1 box
create_atoms 1 box
displace_atoms all random 0.02 0.02 0.02 8231 units box
set type 1 diameter 1.0
set type 1 density 1.0
velocity all create 0.01 5521 loop geom
# drift along x plus a shear profile in z
variable vshear atom 1.0+0.3*sin(2*PI*z/lz)
velocity all set v_vshear NULL NULL sum yes units box
"""

PAIR = """\
timestep {dt!r}
pair_style ssdem overlap/warn 0.3
pair_coeff * * kn 1e4 en 0.5 et 0.5 mus {mus}
neighbor 0.1 bin
neigh_modify delay 0 every 100 check no
"""

INTEGRATE = "fix 1 all nve/sphere\n"

DUMP = ("write_dump all custom {name}.dump id xu yu zu vx vy vz omegax omegay omegaz "
        "modify format float %.17g\n")

TRACK = """\
compute pr all property/atom proc
compute cn all contact/atom
""" + pkdtest.computes_current("pr", "cn") + """\
run 0
write_dump all custom start.dump id c_pr c_cn modify format float %.17g
"""
TRACK_END = "write_dump all custom end_owner.dump id c_pr c_cn modify format float %.17g\n"


def initial_data():
    """The initial state, built once on one rank and written as a data file, so that every
    run starts from the same atoms with the same IDs (create_atoms numbers atoms by rank)."""
    def build():
        r = pkdtest.run(HEAD.format(newton="on") + BUILD.format(spacing=SPACING, nx=NX, ny=NY,
                                                              nz=NZ) +
                        "write_data packing.data\n", "par_initial")
        return r.workdir / "packing.data"
    return cached("data", build)


def deck(newton="on", mus=0.5, body="run {n}\n", n=N_STEPS, track=False):
    d = HEAD.format(newton=newton) + f"read_data {initial_data()}\n"
    d += PAIR.format(dt=DT, mus=mus) + INTEGRATE
    if track:
        d += TRACK
    d += body.format(n=n)
    if track:
        d += TRACK_END
    return d + DUMP.format(name="final")


read_dump = pkdtest.read_atoms


def max_diff(a, b, keys=("xu", "yu", "zu")):
    assert a.keys() == b.keys(), "atom sets differ"
    return max(abs(a[i][k] - b[i][k]) for i in a for k in keys)


def neighbor_builds(run):
    """'Neighbor list builds = N' of the last run in the output."""
    n = [int(l.split("=")[1]) for l in run.output.splitlines()
         if l.startswith("Neighbor list builds")]
    return n[-1] if n else 0


# Round-off. Every contact is evaluated with the same arithmetic on every rank (the lower ID
# is always "p"), so 1 vs 2 ranks differ only in the order in which each sphere's ~6 contact
# forces are summed: ~1e-16 relative per step. Over N_STEPS steps of a dense, damped packing
# that grows only mildly (measured while writing this test: after 4000 steps 1 vs 2 ranks
# differ by 3.5e-13 in positions, velocities and spins; two 1-rank runs with atom sorting on
# and off, i.e. only the summation order changed, by 6e-15 in positions; the frictionless
# variant by 1.6e-12). POS_TOL = 1e-10 (in units of the
# diameter) allows four decades of growth above that and is still ~1e7 times below the effect
# of losing the history once (check 2: ~1e-3).
POS_TOL = 1.0e-10


_CACHE = {}


def cached(key, fn):
    if key not in _CACHE:
        _CACHE[key] = fn()
    return _CACHE[key]


def reference_1rank():
    return cached("ref", lambda: pkdtest.run(deck(), "par_ref_1rank"))


def test_rank_count_invariance():
    ref = reference_1rank()
    ref_final = read_dump(ref.workdir / "final.dump")
    notes = []
    for newton in ("on", "off"):
        for np_ in (1, 2):
            if newton == "on" and np_ == 1:
                continue    # the reference itself
            r = pkdtest.run(deck(newton=newton, track=(np_ == 2)), f"par_{np_}rank_newton{newton}",
                            nprocs=np_)
            d = max_diff(ref_final, read_dump(r.workdir / "final.dump"),
                         ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz"))
            assert d <= POS_TOL, (f"{np_} ranks, newton {newton}: max |dx|,|dv|,|dw| = {d:.3g} vs "
                                  f"1 rank, newton on (tolerance {POS_TOL:g})")
            note = f"{np_} ranks newton {newton}: {d:.1e}"
            if np_ == 2:
                # the run really migrated contacting spheres between the ranks, at many
                # re-neighborings
                builds = neighbor_builds(r)
                start = read_dump(r.workdir / "start.dump")
                end = read_dump(r.workdir / "end_owner.dump")
                moved = [i for i in start if start[i]["c_pr"] != end[i]["c_pr"]]
                in_contact = [i for i in moved if start[i]["c_cn"] >= 3 and end[i]["c_cn"] >= 3]
                assert builds >= 10, f"only {builds} neighbor list builds"
                assert len(in_contact) >= 30, (f"only {len(in_contact)} spheres changed rank "
                                               f"with >= 3 contacts before and after")
                note += f" ({builds} builds, {len(in_contact)} of {len(start)} spheres changed " \
                        f"rank, each with >= 3 contacts)"
            notes.append(note)
    # comm_style tiled with recursive-bisection balancing (its own reverse communication of
    # the newton list's ghost histories, and sub-domains that move)
    r = pkdtest.run(deck(body="comm_style tiled\nfix bal all balance 100 1.05 rcb\nrun {n}\n"),
                    "par_2rank_tiled", nprocs=2)
    d = max_diff(ref_final, read_dump(r.workdir / "final.dump"),
                 ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz"))
    assert d <= POS_TOL, (f"2 ranks, comm_style tiled + fix balance rcb: max |dx|,|dv|,|dw| = "
                          f"{d:.3g} vs 1 rank (tolerance {POS_TOL:g})")
    notes.append(f"2 ranks newton on, comm_style tiled + balance rcb: {d:.1e}")
    return "; ".join(notes)


def test_history_sensitivity():
    """A history bug (history lost on migration) must break test_rank_count_invariance. Lost
    history means springs restarting from zero; two proxies for it, both 1 rank:
    (a) the history of every contact dropped once, at mid-run (pair style replaced and
        re-created between two runs: the new ssdem instance starts with no history);
    (b) no friction at all (mus = 0: no springs).
    Both must move the spheres by far more than POS_TOL; we demand 1e4 x POS_TOL."""
    ref_final = read_dump(reference_1rank().workdir / "final.dump")
    half = N_STEPS // 2
    reset_body = (f"run {half}\n"
                  "pair_style zero 1.0\npair_coeff * *\n" +
                  PAIR.format(dt=DT, mus=0.5) +
                  f"run {N_STEPS - half}\n")
    reset = pkdtest.run(deck(body=reset_body), "par_history_reset")
    d_reset = max_diff(ref_final, read_dump(reset.workdir / "final.dump"))
    nofric = pkdtest.run(deck(mus=0.0), "par_no_friction")
    d_nofric = max_diff(ref_final, read_dump(nofric.workdir / "final.dump"))
    # and the control: a run break alone (run N/2; run N/2) keeps the history
    brk = pkdtest.run(deck(body=f"run {half}\nrun {N_STEPS - half}\n"), "par_run_break")
    d_brk = max_diff(ref_final, read_dump(brk.workdir / "final.dump"))
    assert d_brk <= POS_TOL, f"run break alone changed positions by {d_brk:.3g}"
    assert d_reset >= 1e4 * POS_TOL, f"history reset changed positions only by {d_reset:.3g}"
    assert d_nofric >= 1e4 * POS_TOL, f"mus = 0 changed positions only by {d_nofric:.3g}"
    return (f"history reset at N/2: {d_reset:.2e}; mus = 0: {d_nofric:.2e}; "
            f"run break only: {d_brk:.1e}")


# ---------------------------------------------------------------------------------------------
# restart round trip

RESTART_READ = HEAD.replace("comm_modify vel yes\n", "{comm}") + """\
read_restart half.restart
# neighbor settings are not stored in restart files (LAMMPS docs): restate them, so that both
# runs re-neighbor and sort atoms at the same steps
neighbor 0.1 bin
neigh_modify delay 0 every 100 check no
fix 1 all nve/sphere
run {n}
""" + DUMP.format(name="final")


def copy_restart(src_run, name, file="half.restart"):
    """src_run's restart file, as half.restart of the run directory name (RESTART_READ's)."""
    (pkdtest.WORK / name).mkdir(parents=True, exist_ok=True)
    (pkdtest.WORK / name / "half.restart").write_bytes((src_run.workdir / file).read_bytes())


def round_trip(mus, tag):
    """For 1 and 2 ranks: the 2N-step run vs (a) run N; run N in one process and (b) run N,
    write_restart, then a new process: read_restart (which must restore the pair style, its
    coefficients, the contact history and comm_modify vel yes: the deck restates none of
    them, only fix nve/sphere and the neighbor settings, which restart files do not keep),
    run N. Returns (notes, failures)."""
    n = N_STEPS // 2
    keys = ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
    notes, failures = [], []
    for np_ in (1, 2):
        full = pkdtest.run(deck(n=2 * n, mus=mus), f"restart{tag}_full_{np_}", nprocs=np_)
        a = read_dump(full.workdir / "final.dump")
        brk = pkdtest.run(deck(body="run {n}\nrun {n}\n", n=n, mus=mus),
                          f"restart{tag}_break_{np_}", nprocs=np_)
        d_brk = max_diff(a, read_dump(brk.workdir / "final.dump"), keys)
        first = pkdtest.run(deck(body="run {n}\nwrite_restart half.restart\n", n=n, mus=mus),
                            f"restart{tag}_a_{np_}", nprocs=np_)
        copy_restart(first, f"restart{tag}_b_{np_}")
        second = pkdtest.run(RESTART_READ.format(newton="on", comm="", n=n),
                             f"restart{tag}_b_{np_}", nprocs=np_)
        d = max_diff(a, read_dump(second.workdir / "final.dump"), keys)
        # (c) the restart file written at step N by the restart command, in the middle of
        # the 2N-step run (a step that is not a run's last, where the state fix must keep the
        # drift velocities the file needs)
        mid = pkdtest.run(deck(body=f"restart {n} mid.*.restart\nrun {2 * n}\n", mus=mus),
                          f"restart{tag}_mid_{np_}", nprocs=np_)
        copy_restart(mid, f"restart{tag}_midb_{np_}", f"mid.{n}.restart")
        third = pkdtest.run(RESTART_READ.format(newton="on", comm="", n=n),
                            f"restart{tag}_midb_{np_}", nprocs=np_)
        d_mid = max_diff(a, read_dump(third.workdir / "final.dump"), keys)
        # Tolerance POS_TOL, as for the rank count: the restarted run (and the run after a
        # break) rebuilds its neighbor lists at step N where the continuous one did not, so
        # the contact forces are summed in another order from there on: round-off, grown over
        # N steps; measured for this system, 1 vs 2 ranks and atom sorting on vs off (pure
        # summation-order changes) differ by 1e-12..1e-14 after 4000 steps. Positions ~1..8,
        # velocities ~1: 1e-10 absolute is ~1e-11 relative.
        notes.append(f"{np_} ranks: restart {d:.1e}, mid-run restart {d_mid:.1e}, "
                     f"run break {d_brk:.1e}")
        if d_mid > POS_TOL:
            failures.append(f"{np_} ranks: the restart file written by 'restart {n}' during "
                            f"the 2N-step run continues {d_mid:.3g} away from it (tolerance "
                            f"{POS_TOL:g})")
        if d_brk > POS_TOL:
            failures.append(f"{np_} ranks: 'run {n}; run {n}' differs from 'run {2 * n}' by "
                            f"{d_brk:.3g} (tolerance {POS_TOL:g}): a run break is not "
                            f"transparent (the restart below cannot be either)")
        if d > POS_TOL:
            msg = (f"{np_} ranks: restart round trip differs from the 2N-step run by {d:.3g} "
                   f"(tolerance {POS_TOL:g})")
            if mus > 0 and "Unused restart file peratom fix info" in second.output:
                msg += ("; LAMMPS reported 'Unused restart file peratom fix info' for the "
                        "pair's internal fix: the contact history in the restart file was not "
                        "restored")
                # diagnosis: the same restart with the pair style re-created after
                # read_restart: its history fix is then created after LAMMPS has read the
                # per-atom fix list of the restart file, and gets the history
                copy_restart(first, f"restart{tag}_c_{np_}")
                body = "pair_style zero 1.0\npair_coeff * *\n" + PAIR.format(dt=DT, mus=mus)
                c_deck = RESTART_READ.format(newton="on", comm="", n=n).replace(
                    "fix 1 all nve/sphere\n", body + "fix 1 all nve/sphere\n")
                third = pkdtest.run(c_deck, f"restart{tag}_c_{np_}", nprocs=np_)
                d_c = max_diff(a, read_dump(third.workdir / "final.dump"), keys)
                msg += (f"; with the pair style re-created after read_restart the difference "
                        f"is {d_c:.3g}")
            failures.append(msg)
    return notes, failures


def test_restart_round_trip():
    """Frictional (stuck contacts: the history matters). Sensitivity: test_history_sensitivity's
    reset run is exactly "the 2N-step run with the history lost at step N" (the same deck,
    reset at N_STEPS/2) and is ~1e-2 off, 1e8 x the tolerance; so a restart that loses the
    history fails here."""
    notes, failures = round_trip(0.5, "")
    if failures:
        raise AssertionError("\n".join(failures))
    return "; ".join(notes)


def test_restart_with_contacts_on_one_rank_only():
    """Restart files give every atom's per-atom record the width rank 0 reports; the contact
    history fix must report the largest over all ranks. Here the spheres of the low-x half are
    deleted, so on 2 ranks (the box split in x) rank 0 holds no atoms at first and rank 1 all
    the contacts: round trip (N, write_restart, read_restart, N) against 2N on 2 ranks."""
    n = N_STEPS // 4
    keys = ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
    cut = "region lowx block INF $(xlo+0.5*lx) INF INF INF INF units box\n" \
          "delete_atoms region lowx\n"
    full = pkdtest.run(deck(body=cut + "run {n}\nrun {n}\n", n=n), "restart_uneven_full",
                       nprocs=2)
    first = pkdtest.run(deck(body=cut + "run {n}\nwrite_restart half.restart\n", n=n),
                        "restart_uneven_a", nprocs=2)
    copy_restart(first, "restart_uneven_b")
    second = pkdtest.run(RESTART_READ.format(newton="on", comm="", n=n), "restart_uneven_b",
                         nprocs=2)
    d = max_diff(read_dump(full.workdir / "final.dump"),
                 read_dump(second.workdir / "final.dump"), keys)
    assert d <= POS_TOL, f"restart with contacts on rank 1 only differs by {d:.3g}"
    return f"{d:.1e}"


def test_restart_round_trip_frictionless():
    """Damped, frictionless (mus = 0: no contact history at all, so this isolates everything a
    restart must carry besides the history: positions, velocities, spins, coefficients, and
    any per-atom state the dashpots use). Measured for this system: 1 vs 2 ranks and sorting
    on vs off differ by 1.6e-12 after 4000 steps: round-off stays below POS_TOL here too."""
    notes, failures = round_trip(0.0, "_nofric")
    if failures:
        raise AssertionError("\n".join(failures))
    return "; ".join(notes)


# ---------------------------------------------------------------------------------------------
# rolling and twisting friction: their contact ages across migration and restart

ROLLING = "0.5 mur 0.1 mut 0.1"    # PAIR's "mus {mus}", followed by rolling and twisting
# A uniform drift of 3 more along x (the contact forces are Galilean invariant), re-neighboring
# every 50 steps (each sphere moves <= 4.3 x 50 h = 0.022 between builds, within half the
# skin), and the packing shifted by -0.1 in x: its lattice planes at the ranks' boundaries
# (x = 0 and 3.88) then reach them between steps 230 and 270, when every contact is older than
# tau (133 steps).
ROLL_BODY = ("velocity all set 3 0 0 sum yes units box\n"
             "neigh_modify delay 0 every 50 check no\n"
             "displace_atoms all move -0.1 0 0 units box\n")
ROLL_HALF = 200
OWNERS_MID = "write_dump all custom mid_owner.dump id c_pr c_cn modify format float %.17g\n"


def test_rolling_twisting_across_ranks_and_restart():
    """Rolling and twisting friction act only on contacts older than their contact time
    tau = 0.0133 (133 steps; docs/pair_ssdem.md), so the contact's age is history that must
    travel with migrating atoms and through restart files. The packing's contacts exist from
    step 0; the drift (ROLL_BODY) carries two lattice planes across the ranks' boundaries
    between steps 200 and 400 (measured: 72 spheres, each with >= 3 contacts, change rank
    there; asserted >= 30). Rolling friction (a torque of fixed size along v_rot / |v_rot|)
    switches direction when the rolling speed crosses zero, so round-off grows far faster than
    with sliding friction alone: the same 1-rank run with only the summation order changed
    (atom sorting off) differs by d_round (measured 9.8e-10 after 400 steps; 2e-2 after 1000:
    the run is kept short). Asserted: 1 vs 2 ranks within max(1e-10, 100 d_round) (measured
    6.4e-11); the restart round trip (200 steps, write_restart, read_restart in a new process,
    200 more, across the migrations) bitwise on 1 rank (the restart falls on a re-neighboring
    step of the continuous run, which builds its lists from the same atoms in the same order)
    and within the same bound on 2 ranks (measured 0 on both). Sensitivity: the ages zeroed on
    migration (a deliberate break of FixSsdemState::unpack_exchange) gave 1 vs 2 ranks 0.97;
    losing every contact's history once at step 200 (0.39) and running without rolling and
    twisting (2.1) must differ by more than 1e3 times the bound."""
    n = ROLL_HALF
    keys = ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
    final = lambda r: read_dump(r.workdir / "final.dump")
    split = ROLL_BODY + "run {n}\nrun {n}\n"
    ref = final(pkdtest.run(deck(mus=ROLLING, n=n, body=split), "roll_1rank"))
    nosort = pkdtest.run(deck(mus=ROLLING, n=n, body="atom_modify sort 0 0.0\n" + split),
                         "roll_1rank_nosort")
    d_round = max_diff(ref, final(nosort), keys)
    bound = max(1e-10, 100 * d_round)
    two = pkdtest.run(deck(mus=ROLLING, n=n, body=ROLL_BODY + "run {n}\n" + OWNERS_MID +
                           "run {n}\n", track=True), "roll_2rank", nprocs=2)
    d12 = max_diff(ref, final(two), keys)
    mid, end = read_dump(two.workdir / "mid_owner.dump"), read_dump(two.workdir / "end_owner.dump")
    migrated = [i for i in mid if mid[i]["c_pr"] != end[i]["c_pr"] and
                mid[i]["c_cn"] >= 3 and end[i]["c_cn"] >= 3]
    assert len(migrated) >= 30, f"only {len(migrated)} spheres in contact changed rank after step {n}"
    assert d12 <= bound, f"1 vs 2 ranks differ by {d12:.3g} > {bound:.3g} (d_round {d_round:.3g})"
    notes = [f"d_round {d_round:.2g}; {len(migrated)} spheres in contact changed rank after "
             f"step {n}; 1 vs 2 ranks {d12:.2g}"]
    read = RESTART_READ.format(newton="on", comm="", n=n).replace(
        "neigh_modify delay 0 every 100 check no", "neigh_modify delay 0 every 50 check no")
    for np_, full in ((1, ref), (2, final(two))):
        first = pkdtest.run(deck(mus=ROLLING, n=n, body=ROLL_BODY + "run {n}\n"
                                 "write_restart half.restart\n"), f"roll_restart_a_{np_}", nprocs=np_)
        copy_restart(first, f"roll_restart_b_{np_}")
        second = pkdtest.run(read, f"roll_restart_b_{np_}", nprocs=np_)
        d = max_diff(full, final(second), keys)
        limit = 0.0 if np_ == 1 else bound
        assert d <= limit, f"{np_} ranks: restart round trip differs by {d:.3g} > {limit:.3g}"
        notes.append(f"restart on {np_}: {d:.2g}")
    reset = pkdtest.run(deck(mus=ROLLING, n=n, body=ROLL_BODY + "run {n}\n"
                             "pair_style zero 1.0\npair_coeff * *\n" +
                             PAIR.format(dt=DT, mus=ROLLING) + "run {n}\n"), "roll_reset")
    off = pkdtest.run(deck(mus=0.5, n=n, body=split), "roll_off")
    d_reset, d_off = max_diff(ref, final(reset), keys), max_diff(ref, final(off), keys)
    assert min(d_reset, d_off) > 1e3 * bound, \
        f"history reset {d_reset:.3g}, no rolling/twisting {d_off:.3g}: not far above {bound:.3g}"
    notes.append(f"history reset at {n}: {d_reset:.2g}; mur = mut = 0: {d_off:.2g}")
    return "; ".join(notes)


def test_run_after_fix_halt():
    """A run that fix halt stops before its last step has not kept the drift velocities of
    its last force evaluation (the state fix keeps them only where a later setup is known to
    need them): the next run's setup starts the prediction afresh, as a first run does, which
    changes one step's dashpot forces by O(h a C_n). Here two runs in a row are halted, so
    that the second setup must not take the first setup's velocities for the last step's.
    The continuation must be finite and stay far closer to the uninterrupted run than losing
    the contact history does (test_history_sensitivity: ~7e-3): below 1e-5 (measured:
    9.4e-10; 1.6e-4 when the second setup took the first setup's velocities)."""
    third = N_STEPS // 3
    full = read_dump(reference_1rank().workdir / "final.dump")
    body = (f"variable stop equal step>={third}\n"
            "fix halt all halt 1 v_stop == 1 error continue\n"
            f"run {N_STEPS}\n"
            "unfix halt\n"
            f"variable stop equal step>={2 * third}\n"
            "fix halt all halt 1 v_stop == 1 error continue\n"
            f"run {N_STEPS} upto\n"
            "unfix halt\n"
            f"run {N_STEPS} upto\n")
    run = pkdtest.run(deck(body=body), "par_halt")
    assert run.output.count("Fix halt condition") == 2, "fix halt did not stop both runs"
    halted = read_dump(run.workdir / "final.dump")
    keys = ("xu", "yu", "zu", "vx", "vy", "vz", "omegax", "omegay", "omegaz")
    assert all(math.isfinite(a[k]) for a in halted.values() for k in keys), "NaN after halt"
    d = max_diff(full, halted, keys)
    assert d < 1e-5, f"run after fix halt differs from the uninterrupted run by {d:.3g}"
    return f"differs by {d:.1e} from the uninterrupted run"


if __name__ == "__main__":
    pkdtest.main([test_rank_count_invariance, test_history_sensitivity, test_restart_round_trip,
                  test_restart_round_trip_frictionless,
                  test_restart_with_contacts_on_one_rank_only,
                  test_rolling_twisting_across_ranks_and_restart, test_run_after_fix_halt])
