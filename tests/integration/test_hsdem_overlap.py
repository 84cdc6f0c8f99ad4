"""fix hsdem's overlap adjust (docs/fix_hsdem.md "Overlaps"): overlapping pairs moved apart
to touching, mass-weighted, once a step; on 1 and 2 ranks.
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import HEAD  # noqa: E402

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


if __name__ == "__main__":
    pkdtest.main([test_overlap_adjust])
