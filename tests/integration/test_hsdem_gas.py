"""fix hsdem on a granular gas in a periodic box: an elastic gas keeps its energy; free cooling
follows Haff's law; 1 vs 2 ranks and a restart round trip give the same collisions and
state; many merges keep mass and momentum.
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import DUMP, HEAD, final_rows  # noqa: E402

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


if __name__ == "__main__":
    pkdtest.main([test_many_merges_conserve_mass_and_momentum, test_elastic_gas_conserves_energy,
                  test_haff_law, test_rank_invariance_and_restart])
