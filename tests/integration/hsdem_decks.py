"""What the fix hsdem test files share: the head of their decks (lj units, spheres), the
dump of the end state and its reading, two-body decks, and the per-event log."""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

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


def event_rows(r):
    """The per-event log's lines (step, time, kind, id1, id2, speed) as lists of words."""
    return [line.split() for line in (r.workdir / "events.log").read_text().splitlines()
            if not line.startswith("#")]
