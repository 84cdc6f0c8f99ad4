"""Conservation of linear and angular momentum by pair_style ssdem in an isolated cluster.

48 polydisperse spheres, no walls, no gravity, no external force, start on a jittered lattice
with a converging velocity field (so they collide and stay packed for many contact times), a net
drift and a net rotation (so the conserved totals are not trivially zero), random velocities and
random spins. Every term is on: normal and tangential dashpots, Coulomb friction, rolling and
twisting friction.

Why these are conserved to round-off, and not only to O(h^k): the kernel applies equal and
opposite forces to the two spheres of a contact (pair_ssdem.cpp: f[i] += F, f[j] -= F) and
torques whose sum with the orbital torque of the pair cancels exactly in exact arithmetic: the
tangential force F_T acts at lever arms l_p and l_n with l_p + l_n = |rho| (ssdem_contact.h:
l_n = r - l_p), so l_p n x F_T + l_n n x F_T + (x_p - x_n) x F_T = 0, the normal force is
central, and the rolling and twisting torques are couples (+M on p, -M on n). Velocity Verlet
(fix nve/sphere) preserves this step by step: a half kick changes sum(m v) by h/2 sum(F) = 0
and L by h/2 (sum x x F + sum T) = 0 at the same positions, and a drift x += h v leaves
sum(m x x v) unchanged since v x v = 0. What remains is floating-point round-off.
"""

import math
import os
import re

import numpy as np

import pkdtest

DENSITY = 2500.0
N_SIDE = (4, 4, 3)          # 48 spheres
SPACING = 0.0225            # m; radii in [0.009, 0.011], so gaps of 0.5-4.5 mm
STEPS = 4000
DUMP_EVERY = 100


def make_cluster(seed=2012):
    rng = np.random.default_rng(seed)
    grid = np.array([(i, j, k) for i in range(N_SIDE[0]) for j in range(N_SIDE[1])
                     for k in range(N_SIDE[2])], dtype=float)
    x = (grid - grid.mean(axis=0)) * SPACING
    radius = rng.uniform(0.009, 0.011, len(x))
    x += rng.uniform(-0.5e-4, 0.5e-4, x.shape)      # jitter: no symmetric head-on stacks
    v = -8.0 * x                                      # converge at 8/s: ~0.18 m/s between rows
    v += rng.normal(0.0, 0.05, x.shape)               # thermal part
    v += np.array([0.02, -0.01, 0.015])               # net drift
    v += np.cross(np.array([0.0, 0.0, 3.0]), x)       # net rotation about z, 3 rad/s
    omega = rng.normal(0.0, 15.0, x.shape)            # spins ~ v/R
    return x, radius, v, omega


def data_file(x, radius, v, omega):
    lines = ["pkddem conservation cluster", "", f"{len(x)} atoms", "1 atom types", "",
             "-0.2 0.2 xlo xhi", "-0.2 0.2 ylo yhi", "-0.2 0.2 zlo zhi", "", "Atoms # sphere", ""]
    for i, (xi, ri) in enumerate(zip(x, radius), start=1):
        lines.append(f"{i} 1 {2 * ri:.17g} {DENSITY:.17g} {xi[0]:.17g} {xi[1]:.17g} {xi[2]:.17g}")
    lines += ["", "Velocities", ""]
    for i, (vi, wi) in enumerate(zip(v, omega), start=1):
        lines.append(f"{i} " + " ".join(f"{c:.17g}" for c in (*vi, *wi)))
    return "\n".join(lines) + "\n"


KN = 5.0e4
EN = 0.5

DECK = pkdtest.SPHERES_HEAD + """newton {newton}
read_data cluster.data
pair_style ssdem
pair_coeff * * kn {kn:.17g} en {en} et 0.6 mus 0.5 mur {mur} mut {mut}
neighbor 0.002 bin
fix 1 all nve/sphere
timestep {h:.17g}
dump d all custom {every} dump.txt id mass radius x y z vx vy vz omegax omegay omegaz
dump_modify d format float %.17g sort id
thermo 1000
run {steps}
print "PKD natoms $(atoms)"
"""


def timestep(radius):
    # the smallest pair (two of the lightest spheres) has the shortest contact time
    m = DENSITY * 4.0 / 3.0 * math.pi * np.min(radius) ** 3
    mu = m / 2.0
    return pkdtest.contact_time(KN, EN, mu) / 50.0    # tau/50


def read_dump(path):
    """Frames of the dump as arrays with columns id mass radius x y z vx vy vz wx wy wz."""
    frames, lines = [], path.read_text().splitlines()
    i = 0
    while i < len(lines):
        assert lines[i].startswith("ITEM: TIMESTEP")
        n = int(lines[i + 3])
        rows = np.array([[float(c) for c in ln.split()] for ln in lines[i + 9:i + 9 + n]])
        frames.append((int(lines[i + 1]), rows))
        i += 9 + n
    return frames


def totals(rows):
    m, r, x, v, w = rows[:, 1], rows[:, 2], rows[:, 3:6], rows[:, 6:9], rows[:, 9:12]
    inertia = 0.4 * m * r**2                          # fix nve/sphere's solid sphere
    p = m[:, None] * v
    orbital = np.cross(x, p)
    spin = inertia[:, None] * w
    # scales against which round-off is judged: the sums of the magnitudes of the terms
    p_scale = np.sum(np.linalg.norm(p, axis=1))
    l_scale = np.sum(np.linalg.norm(orbital, axis=1)) + np.sum(np.linalg.norm(spin, axis=1))
    ke = 0.5 * np.sum(m * np.sum(v * v, axis=1)) + 0.5 * np.sum(inertia * np.sum(w * w, axis=1))
    return p.sum(axis=0), (orbital + spin).sum(axis=0), p_scale, l_scale, ke


def contacts(rows):
    x, r = rows[:, 3:6], rows[:, 2]
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=2)
    touching = d < r[:, None] + r[None, :]
    return (np.count_nonzero(touching) - len(r)) // 2


def run_cluster(name, nprocs=1, newton="on", mur=0.1, mut=0.1):
    x, radius, v, omega = make_cluster()
    deck = DECK.format(newton=newton, kn=KN, en=EN, mur=mur, mut=mut, h=timestep(radius),
                       every=DUMP_EVERY, steps=STEPS)
    res = pkdtest.run(deck, name, nprocs=nprocs, files={"cluster.data": data_file(x, radius, v,
                                                                                    omega)})
    assert res["natoms"] == len(x), f"atoms lost: {res['natoms']} of {len(x)}"
    return read_dump(res.workdir / "dump.txt")


def check_conservation(frames, what):
    p0, l0, p_scale, l_scale, ke0 = totals(frames[0][1])
    worst_p = worst_l = 0.0
    for step, rows in frames:
        p, l, _, _, _ = totals(rows)
        worst_p = max(worst_p, np.max(np.abs(p - p0)) / p_scale)
        worst_l = max(worst_l, np.max(np.abs(l - l0)) / l_scale)
    # Tolerance 1e-10 of the summed magnitudes. Each step rounds every force, torque and update
    # to ~1e-16 relative; over 4000 steps with ~100 contacts that accumulates to ~1e-13 (random
    # walk) or 4e-13 (worst case, linear); the dump's 17 digits add 1e-17. A real violation
    # (a reaction missing on a pair split across ranks, a torque with the wrong lever arm, a
    # couple that is not equal and opposite) shows at the size of the contact forces over a
    # step: 1e-4 .. 1 of these scales. 1e-10 sits between with 2-3 decades each way.
    assert worst_p < 1e-10, f"{what}: linear momentum drifts by {worst_p:.2e} relative"
    assert worst_l < 1e-10, f"{what}: angular momentum drifts by {worst_l:.2e} relative"
    # the test is meaningful only if there were collisions: energy must have been dissipated
    # and contacts must have existed: at the busiest dump (the collapse; afterwards the
    # cluster rebounds at en times its speed and thins out) this seed has 24 contacts among
    # 48 spheres; asking for 15 leaves room for changes of the law's details
    ke_end = totals(frames[-1][1])[4]
    busiest = max(contacts(rows) for _, rows in frames)
    assert ke_end < 0.8 * ke0, f"{what}: kinetic energy {ke_end:.3g} of {ke0:.3g}: few collisions"
    assert busiest >= 15, f"{what}: at most {busiest} contacts at once"
    return (f"|dP|/P {worst_p:.1e}, |dL|/L {worst_l:.1e}, KE {ke_end / ke0:.2f} of start, "
            f"up to {busiest} contacts")


def case_one_rank():
    return check_conservation(run_cluster("conservation_np1"), "1 rank")


def case_two_ranks():
    return check_conservation(run_cluster("conservation_np2", nprocs=2), "2 ranks")


def case_two_ranks_newton_off():
    return check_conservation(run_cluster("conservation_np2_newtoff", nprocs=2, newton="off"),
                              "2 ranks, newton off")


def case_every_batch_build_gives_the_same_trajectory():
    """The contact loop's builds (generic, and x86-64-v3 and x86-64-v4 each with and without
    gathers: docs/pair_ssdem.md) run the same IEEE operations in the same order, so the whole
    4000-step collapse, with every term of the law, must come out bit for bit the same in each
    build this CPU runs (the log says which ran; a build the CPU lacks is skipped)."""
    runs = {}
    saved = os.environ.get("PKDDEM_BATCH_BUILD")
    try:
        for build in ("generic", "x86-64-v3", "x86-64-v3-gather", "x86-64-v4",
                      "x86-64-v4-gather"):
            os.environ["PKDDEM_BATCH_BUILD"] = build
            frames = run_cluster(f"conservation_build_{build}")
            log = (pkdtest.WORK / f"conservation_build_{build}" / "log.lammps").read_text()
            ran = re.search(r"contact blocks run the (\S+) build", log)
            assert ran, "the log does not say which build ran"
            if ran.group(1) == build:
                runs[build] = frames[-1][1]
    finally:
        if saved is None:
            os.environ.pop("PKDDEM_BATCH_BUILD", None)
        else:
            os.environ["PKDDEM_BATCH_BUILD"] = saved
    assert "generic" in runs, "the generic build did not run"
    for build, rows in runs.items():
        assert np.array_equal(rows, runs["generic"]), \
            f"{build} differs from generic by {np.max(np.abs(rows - runs['generic'])):.3g}"
    return f"identical final states from {', '.join(runs)}"


def case_rolling_twisting_acted():
    """The same cluster with mur = mut = 0 must end differently: proof that the rolling and
    twisting couples (active only on contacts older than tau) were exercised above."""
    with_couples = run_cluster("conservation_np1")[-1][1]
    without = run_cluster("conservation_np1_nocouples", mur=0.0, mut=0.0)[-1][1]
    diff = np.max(np.abs(with_couples[:, 9:12] - without[:, 9:12]))
    scale = np.max(np.abs(without[:, 9:12]))
    # any real effect of the couples on the spins is far above round-off: ask for 1% of the
    # largest spin
    assert diff > 0.01 * scale, f"spins differ by only {diff:.2e} of {scale:.2e}"
    return f"spins differ by {diff / scale:.2f} of the largest"


if __name__ == "__main__":
    pkdtest.main([case_one_rank, case_two_ranks, case_two_ranks_newton_off,
                  case_every_batch_build_gives_the_same_trajectory, case_rolling_twisting_acted])
