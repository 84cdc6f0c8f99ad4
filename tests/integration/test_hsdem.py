"""fix hsdem in real decks: two-body collisions against the formulas of hard_sphere.h, worked
here in numpy; conservation; Newton's cradle; tunnelling; merging; Haff's law; 1 vs 2 ranks;
restart; malformed commands.

The formulas (seed, "HSDEM: Collision Resolution"): r = x2 - x1, n = r/|r|, v = v2 - v1,
s1 = R1 n, s2 = -R2 n, sigma_i = w_i x s_i, u = v + sigma_2 - sigma_1, u_n = (u.n) n,
u_t = u - u_n, beta = 2/7, I_i = 2/5 m_i R_i^2, mu = m1 m2 / M:
  v1' = v1 + m2/M [(1 + en) u_n + beta (1 - et) u_t],   v2' = v2 - m1/M [...],
  w1' = w1 + beta mu/I1 (1 - et) (s1 x u),            w2' = w2 - beta mu/I2 (1 - et) (s2 x u).
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

BETA = 2.0 / 7.0


def seed_bounce(x1, x2, v1, v2, w1, w2, m1, m2, R1, R2, en, et):
    r = x2 - x1
    n = r / np.linalg.norm(r)
    s1, s2 = R1 * n, -R2 * n
    u = (v2 - v1) + np.cross(w2, s2) - np.cross(w1, s1)
    un = u.dot(n) * n
    ut = u - un
    M, mu = m1 + m2, m1 * m2 / (m1 + m2)
    I1, I2 = 0.4 * m1 * R1**2, 0.4 * m2 * R2**2
    J = (1 + en) * un + BETA * (1 - et) * ut
    return (v1 + m2 / M * J, v2 - m1 / M * J,
            w1 + BETA * mu / I1 * (1 - et) * np.cross(s1, u),
            w2 - BETA * mu / I2 * (1 - et) * np.cross(s2, u))


def contact_time(x1, x2, v1, v2, d):
    r, v = x2 - x1, v2 - v1
    a, b, c = v.dot(v), r.dot(v), r.dot(r) - d * d
    return (-b - math.sqrt(b * b - a * c)) / a


HEAD = """\
units lj
atom_style sphere
atom_modify map array
boundary {boundary}
comm_modify vel yes
region box block {lo} {hi} {lo} {hi} {lo} {hi}
create_box 1 box
"""

DUMP = "write_dump all custom {name}.dump id x y z vx vy vz omegax omegay omegaz mass radius " \
       "modify format float %.17g\n"


def two_body_deck(s, en, et, steps, dt, extra=""):
    lines = [HEAD.format(boundary="f f f", lo=-10, hi=10)]
    s = [tuple(np.asarray(q, dtype=float).tolist() if np.ndim(q) else float(q) for q in b)
         for b in s]
    for k, (x, v, w, m, R) in enumerate(s, start=1):
        lines.append(f"create_atoms 1 single {x[0]!r} {x[1]!r} {x[2]!r}\n"
                     f"set atom {k} diameter {2 * R!r}\nset atom {k} mass {m!r}\n"
                     f"velocity all set 0 0 0\n")
    for k, (x, v, w, m, R) in enumerate(s, start=1):
        lines.append(f"group a{k} id {k}\nvelocity a{k} set {v[0]!r} {v[1]!r} {v[2]!r}\n"
                     f"set atom {k} omega {w[0]!r} {w[1]!r} {w[2]!r}\n")
    lines.append(f"neighbor 1.0 bin\nneigh_modify delay 0 every 1 check yes\n"
                 f"fix hs all hsdem en {en} et {et} {extra}\ntimestep {dt!r}\n"
                 f"thermo_style custom step f_hs[1] f_hs[3]\nrun {steps}\n"
                 f'print "PKD collisions $(f_hs[1])"\nprint "PKD merges $(f_hs[3])"\n'
                 f'print "PKD natoms $(atoms)"\n' + DUMP.format(name="final"))
    return "".join(lines)


def final_rows(r):
    atoms = pkdtest.read_atoms(r.workdir / "final.dump")
    out = {}
    for k, a in atoms.items():
        out[k] = dict(x=np.array([a["x"], a["y"], a["z"]]), v=np.array([a["vx"], a["vy"], a["vz"]]),
                      w=np.array([a["omegax"], a["omegay"], a["omegaz"]]), m=a["mass"], R=a["radius"])
    return out


def test_two_body_against_seed_formulas():
    """Oblique collisions of unequal spheres with spins, for en, et over their ranges: final
    velocities and spins equal the seed's formulas to 1e-12 relative (a dozen flops of
    round-off on O(1) numbers), positions are the straight flights before and after the
    contact time from the quadratic."""
    x1, x2 = np.array([0.0, 0.0, 0.0]), np.array([3.0, 0.7, -0.4])
    v1, v2 = np.array([1.2, 0.1, 0.0]), np.array([-0.8, -0.3, 0.2])
    w1, w2 = np.array([0.5, -1.0, 2.0]), np.array([-1.5, 0.3, 0.8])
    m1, m2, R1, R2 = 1.3, 0.7, 0.6, 0.45
    dt, steps = 0.01, 300
    T = dt * steps
    worst = 0.0
    for en, et in ((1.0, 1.0), (0.8, 0.5), (0.5, 0.0), (1.0, -1.0), (0.3, -0.6)):
        r = pkdtest.run(two_body_deck([(x1, v1, w1, m1, R1), (x2, v2, w2, m2, R2)], en, et,
                                      steps, dt), f"hsdem/two_body_{en}_{et}")
        assert r["collisions"] == 1, f"en {en} et {et}: {r['collisions']} collisions"
        a = final_rows(r)
        tc = contact_time(x1, x2, v1, v2, R1 + R2)
        xa, xb = x1 + v1 * tc, x2 + v2 * tc
        V1, V2, W1, W2 = seed_bounce(xa, xb, v1, v2, w1, w2, m1, m2, R1, R2, en, et)
        for got, want in ((a[1]["v"], V1), (a[2]["v"], V2), (a[1]["w"], W1), (a[2]["w"], W2),
                          (a[1]["x"], xa + V1 * (T - tc)), (a[2]["x"], xb + V2 * (T - tc))):
            err = np.abs(got - want).max() / max(1.0, np.abs(want).max())
            worst = max(worst, err)
            assert err < 1e-12, f"en {en} et {et}: {got} vs {want} ({err:.3g})"
        # conservation: momentum; angular momentum about an arbitrary point
        P0 = m1 * v1 + m2 * v2
        P1 = a[1]["m"] * a[1]["v"] + a[2]["m"] * a[2]["v"]
        q = np.array([0.3, -2.0, 5.0])
        L = lambda x, v, w, m, R: m * np.cross(x - q, v) + 0.4 * m * R * R * w
        L0 = L(x1, v1, w1, m1, R1) + L(x2, v2, w2, m2, R2)
        L1 = sum(L(a[k]["x"], a[k]["v"], a[k]["w"], a[k]["m"], a[k]["R"]) for k in (1, 2))
        assert np.abs(P1 - P0).max() < 1e-13, f"momentum {P1 - P0}"
        assert np.abs(L1 - L0).max() < 1e-12, f"angular momentum {L1 - L0}"
        if en == 1.0 and abs(et) == 1.0:
            K = lambda v, w, m, R: 0.5 * m * v.dot(v) + 0.2 * m * R * R * w.dot(w)
            K0 = K(v1, w1, m1, R1) + K(v2, w2, m2, R2)
            K1 = sum(K(a[k]["v"], a[k]["w"], a[k]["m"], a[k]["R"]) for k in (1, 2))
            pkdtest.assert_close(K1, K0, 1e-13, f"kinetic energy en 1 et {et}")
    return f"5 (en, et) pairs; largest deviation {worst:.2g}"


def cradle_deck(n, nprocs_split=False):
    lines = [HEAD.format(boundary="f f f", lo=-2, hi=2 * n + 4)]
    for k in range(n):
        lines.append(f"create_atoms 1 single {2.0 * k!r} 0 0\n")
    lines.append("set group all diameter 2.0\nset group all mass 1.0\n"
                 "velocity all set 0 0 0\ngroup first id 1\nvelocity first set 1.0 0 0\n"
                 "neighbor 0.5 bin\nneigh_modify delay 0 every 1 check yes\n"
                 "fix hs all hsdem en 1 et 1\ntimestep 0.1\nrun 20\n"
                 'print "PKD collisions $(f_hs[1])"\n' + DUMP.format(name="final"))
    return "".join(lines)


def test_newtons_cradle():
    """Five equal spheres touching in a row, the first moving at 1: elastic collisions pass the
    velocity down the row in four zero-time events; the last leaves at 1, the others rest."""
    notes = []
    for nprocs in (1, 2):
        r = pkdtest.run(cradle_deck(5), f"hsdem/cradle_np{nprocs}", nprocs=nprocs)
        a = final_rows(r)
        for k in range(1, 5):
            assert np.abs(a[k]["v"]).max() < 1e-12, f"np {nprocs}: sphere {k} moves {a[k]['v']}"
        assert abs(a[5]["v"][0] - 1.0) < 1e-12, f"np {nprocs}: last sphere {a[5]['v']}"
        notes.append(f"np {nprocs}: {int(r['collisions'])} collisions")
    return ", ".join(notes)


def test_tunnelling_pair_collides():
    """Two spheres of diameter 0.2 closing at 6 per unit time with h = 0.1: they would pass
    through each other (0.6 per step against a contact distance of 0.2) under a soft contact
    law's step; here they collide and separate. The skin must cover a step's motion: with a too
    small skin the run stops with an ERROR naming the skin needed."""
    deck = lambda skin: (HEAD.format(boundary="f f f", lo=-10, hi=10) +
                         "create_atoms 1 single -1.05 0 0\ncreate_atoms 1 single 1.05 0 0\n"
                         "set group all diameter 0.2\nset group all mass 1.0\n"
                         "group a id 1\ngroup b id 2\nvelocity a set 3 0 0\nvelocity b set -3 0 0\n"
                         f"neighbor {skin} bin\nneigh_modify delay 0 every 1 check yes\n"
                         "fix hs all hsdem\ntimestep 0.1\nrun 10\n"
                         'print "PKD collisions $(f_hs[1])"\n' + DUMP.format(name="final"))
    r = pkdtest.run(deck(0.7), "hsdem/tunnel")
    a = final_rows(r)
    assert r["collisions"] == 1
    assert a[1]["v"][0] == -3.0 and a[2]["v"][0] == 3.0, (a[1]["v"], a[2]["v"])
    assert a[1]["x"][0] < a[2]["x"][0], "they passed through each other"
    bad = pkdtest.run(deck(0.3), "hsdem/tunnel_small_skin", check=False)
    msg = bad.error_text() or ""
    assert bad.returncode != 0 and "skin" in msg and "0.6" in msg, msg or bad.output[-800:]
    return "bounced at full speed; small skin refused: " + msg[:120]


def merge_deck(outcome, speed, spin=0.0, G="G 1.0"):
    return two_body_deck([(np.array([-1.0, 0.05, 0.0]), np.array([speed, 0.0, 0.0]),
                           np.array([0.0, 0.0, spin]), 1.0, 0.5),
                          (np.array([1.0, -0.05, 0.0]), np.array([-speed, 0.1, 0.0]),
                           np.array([0.2, 0.0, 0.0]), 2.0, 0.6)],
                         0.5, 0.5, 100, 0.02, f"outcome {outcome} {G}")


def test_merge_conserves():
    r = pkdtest.run(merge_deck("merge", 0.5), "hsdem/merge")
    assert r["natoms"] == 1 and r["merges"] == 1, (r["natoms"], r["merges"])
    a = final_rows(r)
    (k, s), = a.items()
    assert k == 1, f"the merged atom keeps the lower ID, not {k}"
    m1, m2 = 1.0, 2.0
    pkdtest.assert_close(s["m"], 3.0, 1e-15, "merged mass")
    pkdtest.assert_close(s["R"], (0.5**3 + 0.6**3) ** (1 / 3), 1e-14, "merged radius (volume)")
    P0 = m1 * np.array([0.5, 0, 0]) + m2 * np.array([-0.5, 0.1, 0])
    assert np.abs(s["m"] * s["v"] - P0).max() < 1e-14, f"momentum {s['m'] * s['v']} vs {P0}"
    # angular momentum about the origin: orbital of both + spins, against the merged body's
    T = 2.0
    x1 = np.array([-1.0, 0.05, 0.0]) + T * np.array([0.5, 0, 0])
    x2 = np.array([1.0, -0.05, 0.0]) + T * np.array([-0.5, 0.1, 0])
    L0 = (m1 * np.cross(x1, [0.5, 0, 0]) + m2 * np.cross(x2, [-0.5, 0.1, 0]) +
          0.4 * m2 * 0.36 * np.array([0.2, 0, 0]))
    L1 = s["m"] * np.cross(s["x"], s["v"]) + 0.4 * s["m"] * s["R"] ** 2 * s["w"]
    assert np.abs(L1 - L0).max() < 1e-13, f"angular momentum {L1} vs {L0}"
    return "mass, momentum, angular momentum conserved; volume radius"


def test_merge_escape_threshold():
    """merge/escape 1: v_esc = sqrt(2 G M / (R1 + R2)) = sqrt(6 / 1.1) = 2.335 for G = 1; the
    impact speed here is |v2 - v1| = sqrt((2s)^2 + 0.01). Below: merge; above: bounce. A merged
    spin above sqrt(G M / R^3) also bounces."""
    vesc = math.sqrt(2 * 1.0 * 3.0 / 1.1)
    s_below = 0.5 * math.sqrt((0.97 * vesc) ** 2 - 0.01)
    s_above = 0.5 * math.sqrt((1.03 * vesc) ** 2 - 0.01)
    below = pkdtest.run(merge_deck("merge/escape 1.0", s_below), "hsdem/escape_below")
    above = pkdtest.run(merge_deck("merge/escape 1.0", s_above), "hsdem/escape_above")
    assert below["merges"] == 1 and below["natoms"] == 1, below.values
    assert above["merges"] == 0 and above["natoms"] == 2, above.values
    spinning = pkdtest.run(merge_deck("merge/escape 1.0", 0.3 * vesc, spin=40.0),
                           "hsdem/escape_spin")
    assert spinning["merges"] == 0 and spinning["natoms"] == 2, spinning.values
    return f"v_esc {vesc:.4f}: 0.97 v_esc merges, 1.03 v_esc bounces, fast spin bounces"


GAS = HEAD.format(boundary="p p p", lo=0, hi="{L}") + """\
lattice sc {spacing}
create_atoms 1 box
set group all diameter 1.0
set group all mass 1.0
velocity all create 1.0 {seed} loop geom dist gaussian mom yes rot no
neighbor 1.0 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem en {en} et 1
timestep {dt}
compute ke all ke
variable T equal c_ke*2.0/3.0/atoms
thermo_style custom step time c_ke f_hs[1]
thermo_modify norm no format float %.17g
thermo {every}
"""


def gas_run(name, en, steps, dt=0.02, cells=8, nprocs=1, seed=8841, every=50, equilibrate=0,
            extra=""):
    """A gas from a simple cubic lattice of spacing 1.6 (packing fraction 0.128), cells^3
    spheres of diameter 1 in a periodic box, Maxwellian velocities at T = 1; `equilibrate`
    elastic steps first (the lattice's order relaxes), then `steps` with en. Returns the run and
    the thermo rows (step, time, kinetic energy, collisions) of the second stage."""
    spacing = 1.6
    deck = GAS.format(L=repr(cells * spacing), spacing=repr(spacing ** -3),
                      en=1.0 if equilibrate else en, dt=dt, seed=seed, every=every)
    deck += extra
    if equilibrate:
        deck += (f"run {equilibrate}\nunfix hs\nfix hs all hsdem en {en} et 1\n"
                 "thermo_style custom step time c_ke f_hs[1]\n"
                 "thermo_modify norm no format float %.17g\n")
    deck += f'print "PKD_STAGE"\nrun {steps}\n' + \
        'print "PKD collisions $(f_hs[1])"\nprint "PKD ke $(c_ke:%.17g)"\n' + DUMP.format(name="final")
    r = pkdtest.run(deck, name, nprocs=nprocs, timeout=900)
    rows = []
    text = r.output.split("PKD_STAGE")[-1]
    for line in text.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[0].isdigit():
            try:
                rows.append([float(p) for p in parts])
            except ValueError:
                pass
    return r, np.array(rows)


def test_elastic_gas_conserves_energy():
    r, rows = gas_run("hsdem/gas_elastic", 1.0, 500)
    ke = rows[:, 2]
    drift = np.abs(ke - ke[0]).max() / ke[0]
    assert rows[-1, 3] > 1000, f"only {rows[-1, 3]} collisions"
    assert drift < 1e-12, f"kinetic energy changed by {drift:.3g}"
    return f"{int(rows[-1, 3])} collisions, energy constant to {drift:.2g}"


def test_haff_law():
    """Free cooling, en = 0.9, smooth spheres (et = 1), packing 0.12. Kinetic theory (derived
    in docs/fix_hsdem.md): each collision loses (1 - en^2) T on average, so
    dT/dt = -(1 - en^2) omega T / 3 with the collision rate per particle omega ~ sqrt(T), hence
    T = T0 / (1 + t/t0)^2 with t0 = 6 / ((1 - en^2) omega0). omega0 is measured from the
    collision count (omega / sqrt(T), constant to within 5% over the run as the theory assumes),
    not taken from Enskog's chi. After 300 elastic steps relax the lattice, the run lasts about
    4.5 t0 (T falls to ~1/25), short of the clustering instability at this size; the measured
    T follows Haff within 5% (the scatter of 1728 spheres' kinetic energy is ~2%)."""
    en = 0.9
    r, rows = gas_run("hsdem/haff", en, 3000, cells=12, every=30, equilibrate=300)
    t, ke, ncoll = rows[:, 1] - rows[0, 1], rows[:, 2], rows[:, 3]
    n_atoms = 1728
    # collision rate per particle over blocks of 150 steps (about 1000 collisions even at the
    # end: 3% counting noise), against sqrt(T) at the block's middle
    b = slice(None, None, 5)
    tb, kb, nb = t[b], ke[b], ncoll[b]
    omega = 2.0 * np.diff(nb) / (n_atoms * np.diff(tb))
    ratio = omega / np.sqrt(0.5 * (kb[1:] + kb[:-1]) / kb[0])
    spread = ratio.std() / ratio.mean()
    assert spread < 0.05, f"collision rate not proportional to sqrt(T): spread {spread:.3g}"
    omega0 = ratio.mean()
    t0 = 6.0 / ((1 - en**2) * omega0)
    haff = ke[0] / (1 + t / t0) ** 2
    dev = np.abs(ke / haff - 1).max()
    assert t[-1] > 1.5 * t0, f"run too short: t {t[-1]} vs t0 {t0}"
    assert dev < 0.05, f"largest deviation from Haff's law {dev:.3g}"
    return f"t0 {t0:.3g}, run to {t[-1] / t0:.2g} t0, T/T0 {ke[-1] / ke[0]:.3g}, max deviation {dev:.2g}"


STATE_DECK = """\
units lj
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
{read}
neighbor 1.0 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem en 0.8 et 0.5 log events.log
timestep 0.02
{extra}
run {steps}
print "PKD collisions $(f_hs[1])"
print "PKD merges_total $(f_hs[3])"
""" + DUMP.format(name="final")


def gas_state(nprocs, steps, name, extra="", read=None):
    """The gas of gas_run (125 spheres), read from one data file so that atom IDs do not depend
    on the rank count, with rough inelastic collisions (et = 0.5: spins matter)."""
    data = pkdtest.WORK / "hsdem" / "gas125.data"
    if not data.exists():
        deck = GAS.format(L=repr(5 * 1.6), spacing=repr(1.6 ** -3), en=1.0, dt=0.02, seed=8841,
                          every=50) + f"run 50\nwrite_data {data}\n"
        pkdtest.run(deck, "hsdem/gas125_data")
    read = read or f"read_data {data}"
    return pkdtest.run(STATE_DECK.format(read=read, extra=extra, steps=steps), name,
                       nprocs=nprocs)


def max_state_diff(a, b):
    return max(max(np.abs(a[k][q] - b[k][q]).max() for q in ("x", "v", "w")) for k in a)


def test_rank_invariance_and_restart():
    """A gas in a periodic box: collisions across the rank boundary and the periodic faces.
    1 and 2 ranks make the same collisions and reach the same state to round-off. Round-off
    grows in a gas (each collision amplifies a difference in impact parameter), so its size is
    measured: the same run with one atom moved by 1e-14 differs by d_round; 1 vs 2 ranks must
    differ by no more than 100 d_round (or 1e-12). The restart round trip (N, write_restart,
    read_restart in a new process, N) matches the 2N run to the same bound."""
    steps = 300
    one = gas_state(1, steps, "hsdem/state1")
    two = gas_state(2, steps, "hsdem/state2")
    nudged = gas_state(1, steps, "hsdem/state_nudged",
                       extra="group one id 1\ndisplace_atoms one move 1e-14 0 0 units box")
    a, b, c = final_rows(one), final_rows(two), final_rows(nudged)
    d_round = max_state_diff(a, c)
    bound = max(1e-12, 100 * d_round)
    assert one["collisions"] == two["collisions"], (one["collisions"], two["collisions"])
    d12 = max_state_diff(a, b)
    assert d12 <= bound, f"1 vs 2 ranks differ by {d12:.3g} > {bound:.3g}"
    # the same sequence of collisions: the per-event logs list the same events in the same order
    log = lambda r: [line.split() for line in (r.workdir / "events.log").read_text().splitlines()
                     if not line.startswith("#")]
    la, lb = log(one), log(two)
    assert len(la) == one["collisions"], f"log has {len(la)} lines for {one['collisions']}"
    assert [e[:1] + e[2:5] for e in la] == [e[:1] + e[2:5] for e in lb], \
        "1 and 2 ranks logged different collision sequences"
    dt_max = max(abs(float(x[1]) - float(y[1])) for x, y in zip(la, lb))
    assert dt_max <= bound, f"collision times differ by {dt_max:.3g}"
    notes = [f"{int(one['collisions'])} collisions on 1 and 2 ranks, states differ by {d12:.2g}"
             f" (round-off sensitivity {d_round:.2g})"]
    half = pkdtest.WORK / "hsdem" / "state_half.restart"
    for nprocs in (1, 2):
        pkdtest.run(STATE_DECK.format(read=f"read_data {pkdtest.WORK / 'hsdem' / 'gas125.data'}",
                                      extra="", steps=steps // 2) + f"write_restart {half}\n",
                    f"hsdem/state_first_np{nprocs}", nprocs=nprocs)
        second = gas_state(nprocs, steps // 2, f"hsdem/state_second_np{nprocs}",
                           read=f"read_restart {half}")
        full = a if nprocs == 1 else b
        d = max_state_diff(full, final_rows(second))
        assert d <= bound, f"restart on {nprocs} rank(s) differs by {d:.3g} > {bound:.3g}"
        assert second["collisions"] == one["collisions"], \
            f"collision count carried through restart: {second['collisions']} vs {one['collisions']}"
        notes.append(f"restart np {nprocs}: {d:.2g}")
    return "; ".join(notes)


def test_many_merges_conserve_mass_and_momentum():
    """125 spheres of a periodic gas with outcome merge, over 100 steps: every merge removes
    exactly one atom, so atoms = 125 - merges, and mass and linear momentum are conserved to
    round-off (the merged spheres are bigger and touch neighbours at once: overlap repel)."""
    notes = []
    for nprocs in (1, 2):
        r = gas_state(nprocs, 100, f"hsdem/merges_np{nprocs}",
                      extra="unfix hs\nfix hs all hsdem en 0.5 outcome merge overlap repel\n"
                            "variable px equal mass(all)*vcm(all,x)\n"
                            'print "PKD mass0 $(mass(all):%.17g)"\nprint "PKD px0 $(v_px:%.17g)"')
        rows = final_rows(r)
        mass = sum(a["m"] for a in rows.values())
        px = sum(a["m"] * a["v"][0] for a in rows.values())
        assert len(rows) == 125 - r["merges_total"], (len(rows), r["merges_total"])
        assert r["merges_total"] > 10, f"only {r['merges_total']} merges"
        pkdtest.assert_close(mass, r["mass0"], 1e-13, "total mass")
        assert abs(px - r["px0"]) < 1e-12 * r["mass0"], f"momentum {px} vs {r['px0']}"
        notes.append(f"np {nprocs}: {int(r['merges_total'])} merges, {len(rows)} atoms left")
    return "; ".join(notes)


# Two ranks split at x = 0. On rank 1, pair A (tags 1 and 4) merges in step 1: tag 4, the rank's
# last local atom, dies and its slot is freed; in the same step atom 5 crosses from rank 0 and
# lands in that slot. Pair B (tags 2 and 3) merges in step 10, which deletes rank 1's dead atoms
# again. (Before the fix the arriving atom took the freed slot's stale 'dead' flag and was
# deleted with pair B's: 2 atoms, mass 4 and x momentum 0 were left on 2 ranks.)
MIGRATE_DECK = HEAD.format(boundary="m m m", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nx} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single 1.0 0.5 0.0
create_atoms 1 single 1.0 -0.5 0.0
create_atoms 1 single 1.12 -0.5 0.0
create_atoms 1 single 1.105 0.5 0.0
create_atoms 1 single -0.003 0.0 0.5
set group all diameter 0.1
set group all mass 1.0
group A1 id 1
group B1 id 2
group B2 id 3
group A2 id 4
group C id 5
velocity A1 set 0.5 0 0
velocity A2 set -0.5 0 0
velocity B1 set 0.1 0 0
velocity B2 set -0.1 0 0
velocity C set 1.0 0.01 0
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge
timestep 0.01
run 20
print "PKD merges $(f_hs[3])"
print "PKD atoms $(atoms)"
""" + DUMP.format(name="final")

# A ring of 1000 planetesimals around a central mass (examples/planetesimals without
# self-gravity), read from one data file so that 1 and 2 ranks start from the same bodies.
RING_MAKE = HEAD.format(boundary="m m m", lo=-1.3, hi=1.3) + """\
region outer cylinder z 0 0 1.1 -0.002 0.002 side in
region inner cylinder z 0 0 0.9 -0.002 0.002 side out
region ring intersect 2 outer inner
create_atoms 1 random 1000 7243 ring overlap 0.015 maxtry 100
set group all diameter 0.01
set group all mass 1e-6
variable rc atom sqrt(x*x+y*y)
variable vk atom sqrt(1.0/v_rc)
variable vx0 atom -v_vk*y/v_rc+normal(0.0,0.002,7244)
variable vy0 atom v_vk*x/v_rc+normal(0.0,0.002,7245)
variable vz0 atom normal(0.0,0.001,7246)
set group all vx v_vx0
set group all vy v_vy0
set group all vz v_vz0
write_data {data}
"""

RING_RUN = """\
units lj
atom_style sphere
atom_modify map array
boundary m m m
comm_modify vel yes
read_data {data}
variable r3 atom (x*x+y*y+z*z)^1.5
variable fx atom -mass*x/v_r3
variable fy atom -mass*y/v_r3
variable fz atom -mass*z/v_r3
fix sun all addforce v_fx v_fy v_fz
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem en 0.5 outcome merge/escape 1.0 G 1.0 overlap repel
timestep 0.01
compute wz all property/atom omegaz
variable lz atom mass*(x*vy-y*vx)+0.4*mass*radius*radius*c_wz
compute lz all reduce sum v_lz
run 0 post no
print "PKD mass0 $(mass(all):%.17g)"
print "PKD lz0 $(c_lz:%.17g)"
run 300
print "PKD merges $(f_hs[3])"
print "PKD atoms $(atoms)"
print "PKD mass $(mass(all):%.17g)"
print "PKD lz $(c_lz:%.17g)"
"""


def test_merges_with_migrating_atoms_on_two_ranks():
    """Merged-away atoms leave free slots that atoms migrating from the other rank fill: those
    must arrive alive. A deterministic 5-atom deck (MIGRATE_DECK): on 1 and 2 ranks 2 merges,
    3 atoms left, mass and momentum kept exactly. And a merging ring of 1000 bodies around a
    central mass over 300 steps, on 1 and 2 ranks from the same data file: the same merges,
    bodies = 1000 - merges, mass and L_z kept to round-off."""
    for nprocs in (1, 2):
        r = pkdtest.run(MIGRATE_DECK.format(nx=nprocs), f"hsdem/migrate_np{nprocs}",
                        nprocs=nprocs)
        rows = final_rows(r)
        assert r["merges"] == 2, f"np {nprocs}: {r['merges']} merges, expected 2"
        assert r["atoms"] == 5 - r["merges"] and len(rows) == 3, \
            f"np {nprocs}: {r['atoms']} atoms ({len(rows)} dumped) after 2 merges of 5"
        mass = sum(a["m"] for a in rows.values())
        p = sum(a["m"] * a["v"] for a in rows.values())
        pkdtest.assert_close(mass, 5.0, 1e-14, f"np {nprocs}: total mass")
        assert np.abs(p - np.array([1.0, 0.01, 0.0])).max() < 1e-14, f"np {nprocs}: momentum {p}"
    data = pkdtest.WORK / "hsdem" / "ring1000.data"
    data.parent.mkdir(parents=True, exist_ok=True)
    pkdtest.run(RING_MAKE.format(data=data), "hsdem/ring_data")
    ring = {}
    for nprocs in (1, 2):
        r = pkdtest.run(RING_RUN.format(data=data), f"hsdem/ring_np{nprocs}", nprocs=nprocs)
        assert r["atoms"] == 1000 - r["merges"], \
            f"ring np {nprocs}: {r['atoms']} bodies after {r['merges']} merges of 1000"
        pkdtest.assert_close(r["mass"], r["mass0"], 1e-13, f"ring np {nprocs}: total mass")
        pkdtest.assert_close(r["lz"], r["lz0"], 1e-12, f"ring np {nprocs}: L_z")
        ring[nprocs] = r
    assert ring[1]["merges"] > 50, f"only {ring[1]['merges']} merges in the ring"
    assert ring[1]["merges"] == ring[2]["merges"], \
        f"ring: {ring[1]['merges']} merges on 1 rank, {ring[2]['merges']} on 2"
    return (f"5 atoms: 2 merges, 3 left on 1 and 2 ranks; ring: {int(ring[1]['merges'])} merges "
            f"in 300 steps on 1 and 2 ranks")


def event_rows(r):
    """The per-event log's lines (step, time, kind, id1, id2, speed) as lists of words."""
    return [line.split() for line in (r.workdir / "events.log").read_text().splitlines()
            if not line.startswith("#")]


# Two clusters of 27 spheres (radius 0.1, a 3x3x3 lattice of spacing 0.25) collapse onto their
# centres (velocity V0 - (x - c)) and merge into one body each, of radius 0.1 * 27^(1/3) = 0.3,
# three times the radius the ghost cutoff was set for at init (2 x 0.1 + 2 skin = 0.26). The two
# grown bodies then meet head on at |c_P - c_Q| = 0.6: through the face between 2 ranks, or
# through a periodic face, each 0.3 from it, beyond the other side's ghosts unless the cutoff
# follows the grown radius.
def clusters_deck(boundary, nprocs, centres, drift, steps):
    lines = [HEAD.format(boundary=f"{boundary} f f", lo=-2, hi=2).replace(
        "comm_modify vel yes", f"processors {nprocs} 1 1\ncomm_modify vel yes")]
    for c in centres:
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                for k in (-1, 0, 1):
                    lines.append(f"create_atoms 1 single {c + 0.25 * i!r} {0.25 * j!r} {0.25 * k!r}\n")
    lines.append("set group all diameter 0.2\nset group all mass 1.0\ngroup P id 1:27\ngroup Q id 28:54\n")
    for g, c, v in (("P", centres[0], drift[0]), ("Q", centres[1], drift[1])):
        lines.append(f"variable vx{g} atom {v!r}-(x-({c!r}))\nvariable vy{g} atom -y\n"
                     f"variable vz{g} atom -z\nvelocity {g} set v_vx{g} v_vy{g} v_vz{g}\n")
    lines.append("neighbor 0.03 bin\nneigh_modify delay 0 every 1 check yes\n"
                 "fix hs all hsdem outcome merge overlap repel log events.log\ntimestep 0.01\n"
                 f"run {steps}\n"
                 'print "PKD merges $(f_hs[3])"\nprint "PKD overlaps $(f_hs[4])"\n'
                 'print "PKD atoms $(atoms)"\n' + DUMP.format(name="final"))
    return "".join(lines)


def test_grown_bodies_meet_across_ranks_and_periodic_faces():
    """Bodies grown by merges past the radius the ghost cutoff was set for at init still meet
    other bodies held by another rank or seen through a periodic face: the two grown bodies of
    clusters_deck merge at the analytic time (|c_P - c_Q| - 2 R) / (2 V0), on 1 and 2 ranks, open
    and periodic, with no overlap found on the way (before the fix: 2.49 instead of 2.40 on 2
    ranks, 1.50 instead of 1.40 through the periodic face on 1 rank, met as overlaps)."""
    R = 0.1 * 27 ** (1 / 3)
    notes = []
    for name, boundary, centres, drift, steps in (("open", "f", (-1.5, 1.5), (0.5, -0.5), 260),
                                                  ("periodic", "p", (-1.0, 1.0), (-0.5, 0.5), 160)):
        gap = 3.0 if boundary == "f" else 2.0    # between the centres, through the face
        t_meet = (gap - 2 * R) / 1.0
        sequences = {}
        for nprocs in (1, 2):
            r = pkdtest.run(clusters_deck(boundary, nprocs, centres, drift, steps),
                            f"hsdem/grown_{name}_np{nprocs}", nprocs=nprocs)
            what = f"{name} np {nprocs}"
            assert r["merges"] == 53 and r["atoms"] == 1, f"{what}: {r.values}"
            assert r["overlaps"] == 0, f"{what}: {r['overlaps']} overlaps found (missed contacts)"
            rows = event_rows(r)
            last = rows[-1]
            assert last[2:5] == ["merge", "1", "28"], f"{what}: last event {last}"
            assert abs(float(last[1]) - t_meet) < 1e-10, \
                f"{what}: the grown bodies met at {last[1]}, not at {t_meet!r}"
            (tag, body), = final_rows(r).items()
            pkdtest.assert_close(body["m"], 54.0, 1e-15, f"{what}: mass")
            pkdtest.assert_close(body["R"], 0.1 * 54 ** (1 / 3), 1e-14, f"{what}: radius")
            assert np.abs(body["v"]).max() < 1e-13, f"{what}: momentum {body['v']}"
            assert "WARNING: Fix hsdem" not in r.output, f"{what}: {r.output[-1500:]}"
            sequences[nprocs] = [e[:1] + e[2:5] for e in rows]
        assert sequences[1] == sequences[2], f"{name}: 1 and 2 ranks merged differently"
        notes.append(f"{name}: met at {t_meet:.2f} on 1 and 2 ranks")
    return "; ".join(notes)


# a (tag 1) and b (tag 2) merge at t = 0.002 at x = xa; the merged body (R = 2^(1/3) 0.5) then
# meets c (tag 3), which comes in along x and was within r + r + skin of neither a nor b. On 2
# ranks (split at x = 0) a and b are one rank's, c the other's.
SURVIVOR_DECK = HEAD.format(boundary="f f f", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single {xa!r} -0.502 0.0
create_atoms 1 single {xa!r} 0.502 0.0
create_atoms 1 single {xc!r} 0.0 0.0
set group all diameter 1.0
set group all mass 1.0
group a id 1
group b id 2
group c id 3
velocity a set 0 1 0
velocity b set 0 -1 0
velocity c set {vc!r} 0 0
neighbor {skin!r} bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge overlap repel log events.log
timestep 0.01
run 5
print "PKD merges $(f_hs[3])"
print "PKD overlaps $(f_hs[4])"
""" + DUMP.format(name="final")

# (name, skin, xa, xc, vc): 'near': c is a ghost of the rank that executes the merge of a and b
# (the lower rank, which holds both); 'far': c is 1.132 from the face, beyond the ghost cutoff
# 2 r + 2 skin = 1.1 of a and b's rank, so only the rank that receives the merge can find it.
SURVIVOR_CASES = (("near", 0.1, -0.3, 0.854, -4.0), ("far", 0.05, -0.01, 1.132, -2.0))


def test_merged_body_meets_a_body_of_neither_constituent():
    """After a merge the survivor, larger and at the centre of mass, meets a body that was a
    candidate of neither constituent within the same step, at the analytic time, on 1 and 2
    ranks, found by the rank that executed the merge or by the one that received it, and
    mirrored (before the fix it was met at the start of the next step, t = 0.01, as an
    overlap)."""
    R, r = 0.5 * 2 ** (1 / 3), 0.5
    notes = []
    for name, skin, xa, xc, vc in SURVIVOR_CASES:
        t_meet = (xc - xa - (R + r)) / -vc
        # c is farther than r + r + skin from a and from b when the step starts
        assert math.hypot(xc - xa, 0.502) > 2 * r + skin
        for s in (1, -1):
            for nprocs in (1, 2):
                what = f"{name} side {s} np {nprocs}"
                run = pkdtest.run(SURVIVOR_DECK.format(nprocs=nprocs, xa=xa * s, xc=xc * s,
                                                       vc=vc * s, skin=skin),
                                  f"hsdem/survivor_{name}_{'plus' if s > 0 else 'minus'}_np{nprocs}",
                                  nprocs=nprocs)
                rows = event_rows(run)
                assert [e[:1] + e[2:5] for e in rows] == [["1", "merge", "1", "2"],
                                                          ["1", "merge", "1", "3"]], f"{what}: {rows}"
                assert abs(float(rows[0][1]) - 0.002) < 1e-15, f"{what}: {rows[0]}"
                assert abs(float(rows[1][1]) - t_meet) < 1e-14, \
                    f"{what}: met c at {rows[1][1]}, not at {t_meet!r}"
                assert run["overlaps"] == 0, f"{what}: {run['overlaps']} overlaps"
                (tag, body), = final_rows(run).items()
                pkdtest.assert_close(body["R"], r * 3 ** (1 / 3), 1e-14, f"{what}: radius")
                assert abs(body["m"] * body["v"][0] - vc * s) < 1e-13, \
                    f"{what}: momentum {body['v']}"
                assert "WARNING: Fix hsdem" not in run.output, f"{what}: {run.output[-1500:]}"
        notes.append(f"{name}: c met at t = {t_meet:.6f} in step 1")
    return "; ".join(notes) + " (1 and 2 ranks, both sides)"


# a (tag 1, at x = -1.062, deeper than the ghost cutoff 2 r + 2 skin = 1.05 from the face at 0)
# merges at t = 0.002 with the heavy b (tag 2, mass 100): the merged body jumps to b's side and
# meets p (tag 3, at 1.066: beyond rank 0's ghosts, and rank 1 holds no copy of a) in the same
# step. On 2 ranks no rank can see that pair within the step.
OUTGROWN_DECK = HEAD.format(boundary="f f f", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes {cutoff}") + """\
create_atoms 1 single -1.062 0.0 0.0
create_atoms 1 single -0.06 0.0 0.0
create_atoms 1 single 1.066 0.0 0.0
set group all diameter 1.0
set group all mass 1.0
set atom 2 mass 100.0
group a id 1
group p id 3
velocity all set 0 0 0
velocity a set 1 0 0
velocity p set -1 0 0
neighbor 0.025 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge overlap repel log events.log
timestep 0.01
run 3
print "PKD merges $(f_hs[3])"
print "PKD overlaps $(f_hs[4])"
"""


def test_growth_past_the_ghosts_within_a_step_is_warned():
    """The one case the fix cannot see within the step of a merge: a body that jumps and grows
    past every rank's ghosts at once (OUTGROWN_DECK). On 1 rank it meets p at the analytic time;
    on 2 ranks the fix WARNs, naming a comm_modify cutoff, and p is met as an overlap at the
    next step's start (t = 0.01); with that cutoff 2 ranks equal 1, without a warning."""
    R, r = 0.5 * 2 ** (1 / 3), 0.5
    # the merged body: centre of mass of a (at 0.002: -1.06) and b, velocity 1/101
    X0, V = (-1.06 + 100 * -0.06) / 101, 1.0 / 101
    t_meet = 0.002 + (1.066 - 0.002 - X0 - (R + r)) / (1.0 + V)
    one = pkdtest.run(OUTGROWN_DECK.format(nprocs=1, cutoff=""), "hsdem/outgrown_np1")
    rows = event_rows(one)
    assert [e[2:5] for e in rows] == [["merge", "1", "2"], ["merge", "1", "3"]], rows
    assert abs(float(rows[1][1]) - t_meet) < 1e-14, f"1 rank: met p at {rows[1][1]}, not {t_meet!r}"
    two = pkdtest.run(OUTGROWN_DECK.format(nprocs=2, cutoff=""), "hsdem/outgrown_np2", nprocs=2)
    warned = [line for line in two.output.splitlines() if "WARNING: Fix hsdem" in line]
    assert len(warned) == 1 and "comm_modify cutoff" in warned[0], two.output[-2000:]
    late = event_rows(two)
    assert late[1][:1] + late[1][2:5] == ["2", "merge", "1", "3"] and float(late[1][1]) == 0.01, late
    cutoff = float(warned[0].split("'comm_modify cutoff ")[1].split("'")[0])
    covered = pkdtest.run(OUTGROWN_DECK.format(nprocs=2, cutoff=f"cutoff {cutoff!r}"),
                          "hsdem/outgrown_np2_cutoff", nprocs=2)
    assert [e[:5] for e in event_rows(covered)] == [e[:5] for e in rows], event_rows(covered)
    assert "WARNING: Fix hsdem" not in covered.output, covered.output[-2000:]
    return (f"1 rank: met at {t_meet:.6f}; 2 ranks: warned, met at 0.01; with comm_modify "
            f"cutoff {cutoff}: as 1 rank")


WALL_DECK = HEAD.format(boundary="f f f", lo=-5, hi=5) + """\
create_atoms 1 single 0.3 -0.2 1.0
set group all diameter 0.5
set group all mass 2.0
velocity all set 0.4 0.1 -2.0
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1 {motion} {material}
fix hs all hsdem en {en} walls floor
timestep 0.01
run 100
print "PKD walls $(f_hs[2])"
""" + DUMP.format(name="final")


def test_hard_walls():
    """A sphere (radius 0.25) hits a plane wall: the normal velocity relative to the wall is
    reversed and scaled by en (the wall's own en when it gives one), the tangential part kept
    (smooth, et = 1); the contact time and final position follow from straight flights. Same
    for a wall moving at w toward the sphere: v_n' = w + en (w - v_n)."""
    notes = []
    for name, motion, material, en, w in (("still", "", "", 0.8, 0.0),
                                         ("wall_en", "", "en 0.5", 0.9, 0.0),
                                         ("moving", "velocity 0 0 0.3", "", 0.7, 0.3)):
        r = pkdtest.run(WALL_DECK.format(motion=motion, material=material, en=en),
                        f"hsdem/wall_{name}")
        e = 0.5 if material else en
        assert r["walls"] == 1, f"{name}: {r['walls']} wall collisions"
        a = final_rows(r)[1]
        vz = w + e * (w - (-2.0))
        assert np.abs(a["v"] - np.array([0.4, 0.1, vz])).max() < 1e-12, (name, a["v"], vz)
        # contact when z - 0.25 = w t: 1.0 - 2 t - 0.25 = w t
        tc = 0.75 / (2.0 + w)
        z = 1.0 - 2.0 * tc + vz * (1.0 - tc)
        assert abs(a["x"][2] - z) < 1e-9, (name, a["x"][2], z)
        notes.append(f"{name}: vz {a['v'][2]:.4f}")
    return ", ".join(notes)


# ---- overlap adjust (docs/fix_hsdem.md "Overlaps") -------------------------------------

# x y z R m vx vy vz: two isolated overlapping pairs (1-2 across the rank boundary x = 0,
# approaching; 3-4 inside rank 0) and a chain 5-6-7 across the boundary, unequal masses
ADJUST_ATOMS = [
    (-0.45, 0.0, 0.0, 0.5, 1.0, 0.1, 0.0, 0.0),
    (0.45, 0.0, 0.0, 0.5, 3.0, -0.2, 0.05, 0.0),
    (-2.0, 1.5, 0.0, 0.5, 2.0, 0.0, 0.0, 0.1),
    (-1.2, 1.5, 0.1, 0.4, 0.5, 0.0, -0.1, 0.0),
    (-0.8, -1.5, 0.0, 0.45, 1.0, 0.0, 0.0, 0.0),
    (0.0, -1.5, 0.05, 0.45, 2.0, 0.0, 0.0, 0.0),
    (0.8, -1.5, 0.0, 0.45, 1.5, 0.0, 0.0, 0.0),
]


def adjust_deck(nprocs, steps):
    lines = [HEAD.format(boundary="f f f", lo=-4, hi=4).replace(
        "comm_modify vel yes", f"processors {nprocs} 1 1\ncomm_modify vel yes")]
    for x, y, z, *_ in ADJUST_ATOMS:
        lines.append(f"create_atoms 1 single {x} {y} {z}\n")
    for k, (_, _, _, R, m, vx, vy, vz) in enumerate(ADJUST_ATOMS, start=1):
        lines.append(f"set atom {k} diameter {2 * R}\nset atom {k} mass {m}\ngroup a{k} id {k}\n"
                     f"velocity a{k} set {vx} {vy} {vz}\n")
    lines.append("neighbor 0.5 bin\nneigh_modify delay 0 every 1 check yes\n"
                 "fix hs all hsdem en 0.8 et 0.5 overlap adjust\ntimestep 0.01\n"
                 "thermo_style custom step f_hs[4]\nthermo_modify norm no\nthermo 1\n"
                 "dump traj all custom 1 traj.dump id x y z vx vy vz mass radius\n"
                 "dump_modify traj format float %.17g sort id\n"
                 f"run {steps}\n")
    return "".join(lines)


def dump_frames(path):
    """A custom dump of several snapshots -> [(step, {id: {column: value}})]."""
    frames, lines, k = [], Path(path).read_text().splitlines(), 0
    while k < len(lines):
        step, n = int(lines[k + 1]), int(lines[k + 3])
        columns = lines[k + 8].split()[2:]
        atoms = {}
        for line in lines[k + 9:k + 9 + n]:
            row = dict(zip(columns, map(float, line.split())))
            atoms[int(row["id"])] = row
        frames.append((step, atoms))
        k += 9 + n
    return frames


def test_overlap_adjust():
    """overlap adjust moves each overlapping pair apart along its line of centres to touching,
    mass-weighted, once per step in atom ID order. Checked on 1 and 2 ranks (pair 1-2 and the
    chain 5-6-7 straddle the ranks' boundary), over 8 steps of h = 0.01:
    * the isolated pairs touch after the first step (gap >= -1e-12 of the contact distance;
      measured +2e-3 and +1e-4: pair 1-2, approaching, bounces at once);
    * in the chain, separating 5-6 presses 6 into 7, and each step's pass relieves what is left
      (measured -6.2%, -2.0%, -0.29%, -5.6e-5 of the contact distance after 1, 2, 4, 8 steps):
      asserted falling at every step and below 1e-4 after 8;
    * the centre of mass moves as sum m v t / M (adjust moves none; collisions keep momentum),
      to 1e-14 (measured 1e-16), and the momentum is kept to 1e-14 (measured 1e-17);
    * 4 overlaps found at the first step and the chain's one at each of the next 7 (11 in all;
      f_hs[4]) on both rank counts: every pair counted once (2 ranks counted those across the
      boundary twice: 6 at the first step);
    * 1 and 2 ranks give the same states to 1e-14 (the same moves in the same order)."""
    m = np.array([a[4] for a in ADJUST_ATOMS])
    x0 = np.array([a[:3] for a in ADJUST_ATOMS])
    v0 = np.array([a[5:8] for a in ADJUST_ATOMS])
    R = np.array([a[3] for a in ADJUST_ATOMS])
    states, notes = {}, []
    for nprocs in (1, 2):
        r = pkdtest.run(adjust_deck(nprocs, 8), f"hsdem/adjust_np{nprocs}", nprocs=nprocs)
        frames = dump_frames(r.workdir / "traj.dump")[1:]    # steps 1..8
        gap = lambda x, i, j: (np.linalg.norm(x[i] - x[j]) - R[i] - R[j]) / (R[i] + R[j])
        chain = []
        for step, atoms in frames:
            x = np.array([[atoms[k][c] for c in "xyz"] for k in range(1, 8)])
            v = np.array([[atoms[k][c] for c in ("vx", "vy", "vz")] for k in range(1, 8)])
            t = 0.01 * step
            com = (m[:, None] * x).sum(0) / m.sum()
            com0 = (m[:, None] * (x0 + v0 * t)).sum(0) / m.sum()
            assert np.abs(com - com0).max() < 1e-14, f"np {nprocs} step {step}: centre of mass {com - com0}"
            dp = np.abs((m[:, None] * (v - v0)).sum(0)).max()
            assert dp < 1e-14, f"np {nprocs} step {step}: momentum changed by {dp:.3g}"
            if step == 1:
                for i, j in ((0, 1), (2, 3)):
                    assert gap(x, i, j) >= -1e-12, f"np {nprocs}: pair {i + 1}-{j + 1} still overlaps by {-gap(x, i, j):.3g}"
            chain.append(-min(gap(x, 4, 5), gap(x, 5, 6), 0.0))
        assert all(a > b for a, b in zip(chain, chain[1:]) if a > 1e-12), \
            f"np {nprocs}: chain overlaps per step {chain}"
        assert chain[-1] < 1e-4, f"np {nprocs}: chain still overlaps by {chain[-1]:.3g} after 8 steps"
        found = [int(l.split()[1]) for l in r.output.splitlines()
                 if len(l.split()) == 2 and l.split()[0].isdigit()]
        assert found[1] == 4 and found[-1] == 11, f"np {nprocs}: overlaps found per step {found}"
        states[nprocs] = frames[-1][1]
        notes.append(f"np {nprocs}: chain overlap per step " + " ".join(f"{c:.1g}" for c in chain))
    d = max(abs(states[1][k][c] - states[2][k][c]) for k in states[1] for c in ("x", "y", "z", "vx", "vy", "vz"))
    assert d < 1e-14, f"1 vs 2 ranks differ by {d:.3g}"
    return "; ".join(notes) + f"; 1 vs 2 ranks {d:.1g}"


# ---- hard walls other than planes ------------------------------------------------------

CURVED_WALL_DECK = HEAD.format(boundary="f f f", lo=-3, hi=3).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single {x0[0]!r} {x0[1]!r} {x0[2]!r}
set group all diameter 0.5
set group all mass 2.0
velocity all set {v0[0]!r} {v0[1]!r} {v0[2]!r}
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix w all wall/pkd {wall}
fix hs all hsdem en 0.7 walls w log events.log
timestep 0.01
run {steps}
print "PKD walls $(f_hs[2])"
""" + DUMP.format(name="final")

# wall, its axis projection (None: a flat face z = 0 hit from above), start, velocity
CURVED_WALLS = [
    ("disk", "disk origin 0.4 0 0 orient 0 0 1 radius 1.0", None),
    ("rectangle", "rectangle origin -1 -1 0 vertex1 2 0 0 vertex2 0 2 0", None),
    ("triangle", "triangle origin -1 -1 0 vertex1 3 0 0 vertex2 0 3 0", None),
    ("cylinder-infinite", "cylinder-infinite origin 0 0 0 orient 0 0 1 radius 1.0", "axis"),
    ("cylinder-finite", "cylinder-finite origin 0 0 0 orient 0 0 1 radius 1.0 length 2.0", "axis"),
    ("shell", "shell origin 0 0 0 orient 0 0 1 radius 1.0 open-angle 0", "centre"),
]


def curved_wall_bounce(kind, R=0.25, en=0.7):
    """The analytic first contact and rebound for CURVED_WALLS: flat faces (z = 0, from above)
    and the inside of a cylinder (axis z, radius 1) or a sphere (radius 1) about the origin:
    contact time t from |P (x0 + v t)| = 1 - R, normal n = P x / |P x| (P: the projection
    normal to the axis, or none for the shell), v' = v - (1 + en)(v.n) n (smooth: et = 1)."""
    if kind is None:
        x0, v0 = np.array([-0.3, 0.1, 1.0]), np.array([0.5, 0.0, -2.0])
        t = (x0[2] - R) / -v0[2]
        n = np.array([0.0, 0.0, 1.0])
    else:
        x0, v0 = np.array([-0.3, 0.1, 0.0]), np.array([1.5, 0.4, 0.3 if kind == "axis" else 0.6])
        P = np.diag([1.0, 1.0, 0.0 if kind == "axis" else 1.0])
        a, b, c = (P @ v0).dot(P @ v0), (P @ x0).dot(P @ v0), (P @ x0).dot(P @ x0) - (1 - R) ** 2
        t = (-b + math.sqrt(b * b - a * c)) / a
        n = P @ (x0 + v0 * t)
        n /= np.linalg.norm(n)
    v1 = v0 - (1 + en) * v0.dot(n) * n
    return x0, v0, t, x0 + v0 * t, v1, abs(v0.dot(n))


def test_hard_curved_walls():
    """A sphere (radius 0.25, en 0.7, smooth) bounces once off each wall type fix hsdem takes
    besides a still plane: the face of a disk, a rectangle and a triangle, and the inside of an
    infinite and a finite cylinder and of a closed shell, which are found by conservative
    advancement (docs/fix_wall_pkd.md: never past the contact; the gap left is below 1e-9 of
    the radius, so the contact comes at most 2.5e-10 / v_n = 1.7e-10 early). Against the
    analytic contact (curved_wall_bounce): the event log's time within 3e-10 and its normal
    speed to 1e-8 (the log prints 9 digits); the final velocity and position (straight flights
    before and after) to 1e-9 (a contact 1.7e-10 early turns the normal by ~3e-10 and shifts
    the flight by ~5e-10). Measured: time 3.5e-12 (faces) to 1.3e-11 (cylinders), velocity
    0 to 1.3e-11, position 9e-12 to 2.7e-11. On 1 and 2 ranks (the box split at x = 0, which
    the sphere crosses before or after the contact): the same. With the advancement's gap
    tolerance 1e4 times larger the disk's position is off by 1.35e-8."""
    worst = 0.0
    for name, wall, kind in CURVED_WALLS:
        x0, v0, tc, xc, v1, vn = curved_wall_bounce(kind)
        steps = int(math.ceil((tc + 0.25) / 0.01))
        T = 0.01 * steps
        for nprocs in (1, 2):
            r = pkdtest.run(CURVED_WALL_DECK.format(nprocs=nprocs, x0=x0.tolist(), v0=v0.tolist(),
                                                    wall=wall, steps=steps),
                            f"hsdem/curved_{name}_np{nprocs}", nprocs=nprocs)
            what = f"{name}, {nprocs} rank(s)"
            assert r["walls"] == 1, f"{what}: {r['walls']} wall collisions"
            events = [l.split() for l in (r.workdir / "events.log").read_text().splitlines()
                      if not l.startswith("#")]
            assert len(events) == 1 and events[0][2] == "wall", f"{what}: events {events}"
            t_log, speed = float(events[0][1]), float(events[0][5])
            a = final_rows(r)[1]
            errors = {"contact time": abs(t_log - tc) / 3e-10, "normal speed": abs(speed - vn) / 1e-8,
                      "velocity": np.abs(a["v"] - v1).max() / 1e-9,
                      "position": np.abs(a["x"] - (xc + v1 * (T - tc))).max() / 1e-9}
            for q, e in errors.items():
                assert e <= 1.0, f"{what}: {q} off by {e:.3g} of its tolerance"
            worst = max(worst, abs(t_log - tc))
    return f"6 wall types on 1 and 2 ranks; largest contact time error {worst:.2g}"


BAD = HEAD.format(boundary="f f f", lo=-5, hi=5) + """\
create_atoms 1 single 0 0 0
set group all diameter 1.0
set group all mass 1.0
fix hs all hsdem {args}
run 1
"""
BAD_CASES = [
    ("en_above_one", "en 1.5", ["en", "1.5"]),
    ("en_negative", "en -0.1", ["en", "-0.1"]),
    ("et_below", "et -2", ["et", "-2"]),
    ("en_word", "en soft", ["soft"]),
    ("outcome_unknown", "outcome stick", ["outcome", "stick"]),
    ("merge_escape_no_f", "outcome merge/escape", ["merge/escape"]),
    ("merge_escape_negative", "outcome merge/escape -1", ["merge/escape", "-1"]),
    ("overlap_unknown", "overlap push", ["overlap", "push"]),
    ("collapse_zero", "collapse 0", ["collapse", "0"]),
    ("unknown_keyword", "restitution 0.5", ["restitution"]),
    ("missing_value", "en", ["en", "value"]),
    ("G_negative", "G -3", ["G", "-3"]),
    ("walls_missing_fix", "walls nosuch", ["walls", "nosuch"]),
    ("walls_not_a_wall", "walls", ["walls"]),
    ("log_unwritable", "log /nonexistent/dir/events.log", ["log", "/nonexistent/dir"]),
]


def test_malformed_commands_fail_with_message():
    cases = [(n, BAD.format(args=a), e) for n, a, e in BAD_CASES]
    cases.append(("walls_wrong_style", BAD.replace("fix hs all", "fix push all setforce 0 0 0\nfix hs all")
                  .format(args="walls push"), ["push", "wall/pkd"]))
    cases.append(("atomic_style", BAD.replace("atom_style sphere", "atom_style atomic")
                  .replace("set group all diameter 1.0\nset group all mass 1.0\n", "mass 1 1.0\n")
                  .format(args=""), ["sphere"]))
    cases.append(("metal_merge_escape_no_G", BAD.replace("units lj", "units metal")
                  .format(args="outcome merge/escape 1"), ["G"]))
    overlap = BAD.replace("create_atoms 1 single 0 0 0",
                          "create_atoms 1 single 0 0 0\ncreate_atoms 1 single 0.5 0 0")
    cases.append(("overlap_error", overlap.format(args=""), ["overlap", "1", "2"]))
    assert len(cases) >= 10
    pkdtest.malformed_decks_fail(cases, "hsdem/bad")
    return f"{len(cases)} malformed commands each failed with a message"


if __name__ == "__main__":
    pkdtest.main([test_two_body_against_seed_formulas, test_newtons_cradle,
                  test_tunnelling_pair_collides, test_merge_conserves, test_merge_escape_threshold,
                  test_many_merges_conserve_mass_and_momentum,
                  test_merges_with_migrating_atoms_on_two_ranks,
                  test_grown_bodies_meet_across_ranks_and_periodic_faces,
                  test_merged_body_meets_a_body_of_neither_constituent,
                  test_growth_past_the_ghosts_within_a_step_is_warned, test_hard_walls,
                  test_overlap_adjust, test_hard_curved_walls,
                  test_elastic_gas_conserves_energy, test_haff_law, test_rank_invariance_and_restart,
                  test_malformed_commands_fail_with_message])
