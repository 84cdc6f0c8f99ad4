"""single() (compute pair/local) reports the same contact forces and torques as compute():
per atom, the contacts' forces and torques sum to the atom's force and torque."""

import numpy as np

import pkdtest

DECK = pkdtest.SPHERES_HEAD + """region          box block -0.05 0.05 -0.05 0.05 -0.05 0.05
create_box      2 box
lattice         sc 0.0098
region          blob sphere 0 0 0 0.02 units box
create_atoms    1 region blob
set             type 1 type/fraction 2 0.5 2024
set             type 1 diameter 0.01 density 2500
set             type 2 diameter 0.0099 density 4000
variable        vx atom 0.05*random(-1,1,4928)
variable        vy atom 0.05*random(-1,1,4929)
variable        vz atom 0.05*random(-1,1,4930)
velocity        all set v_vx v_vy v_vz
variable        wx atom 3*(random(-1,1,882)+0.1)
variable        wy atom 3*random(-1,1,883)
variable        wz atom 3*random(-1,1,884)
set             group all omega v_wx v_wy v_wz
pair_style      ssdem
pair_coeff      1 1 kn 1e4 en 0.7 et 0.6 mus 0.5 mur 0.1 mut 0.1
pair_coeff      2 2 kn 2e4 en 0.8 et 0.8 mus 0.3 mur 0.05 mut 0.2
fix             nve all nve/sphere
variable        fx atom -50*x       # hold the blob together (1 N at its rim ~ kn x)
variable        fy atom -50*y
variable        fz atom -50*z
fix             hold all addforce v_fx v_fy v_fz
timestep        5e-6
run             2000                # contacts gather history and age past tau
unfix           hold
compute         c all pair/local fx fy fz p1 p2 p3 p4 p5 p6 p7 p8 p9 p10 p11 p12
compute         e all property/local patom1 patom2
dump            c all local 1 contacts.txt c_e[1] c_e[2] c_c[*]
dump            a all custom 1 atoms.txt id fx fy fz tqx tqy tqz
dump_modify     a sort id format float %.17g
dump_modify     c format float %.17g
run             2                   # snapshots at the setup, after a step and after the last
"""


def read_dumps(path):
    """Each snapshot's rows, as arrays."""
    snapshots = []
    for block in path.read_text().split("ITEM: TIMESTEP")[1:]:
        body = [t for t in block.split("ITEM: ") if t.startswith(("ENTRIES", "ATOMS"))][0]
        snapshots.append(np.array([[float(x) for x in line.split()]
                                   for line in body.splitlines()[1:]]))
    return snapshots


def check_snapshot(contacts, atoms):
    assert len(contacts) > 20, "too few contacts to test"
    index = {int(tag): k for k, tag in enumerate(atoms[:, 0])}
    force = np.zeros((len(atoms), 3))
    torque = np.zeros((len(atoms), 3))
    for row in contacts:
        i, j = index[int(row[0])], index[int(row[1])]
        f_on_i = row[2:5] + row[7:10]        # normal (fx fy fz) + tangential (p3..p5)
        force[i] += f_on_i
        force[j] -= f_on_i
        torque[i] += row[10:13]              # p6..p8
        torque[j] += row[13:16]              # p9..p11
    # The same arithmetic in another order: round-off of the largest contact force.
    scale_f = np.abs(atoms[:, 1:4]).max()
    scale_t = np.abs(atoms[:, 4:7]).max()
    assert np.abs(force - atoms[:, 1:4]).max() < 1e-10 * scale_f
    assert np.abs(torque - atoms[:, 4:7]).max() < 1e-10 * scale_t
    # and the contacts did carry friction, rolling and twisting torques
    assert np.abs(contacts[:, 10:13]).max() > 1e-3 * scale_t
    fn, ft = contacts[:, 5], contacts[:, 6]
    assert np.all(ft <= 0.5 * np.abs(fn) * (1 + 1e-12))    # the larger mus is the limit
    return len(contacts)


def contacts_sum_to_atom_forces_and_torques():
    # at a run's setup and after two steps (where single() must use the drift and predicted
    # velocities the step's forces used, not the end-of-step ones): the first is not the
    # run's last, after which the state fix keeps those only for a compute pair/local
    run = pkdtest.run(DECK, "single")
    contacts = read_dumps(run.workdir / "contacts.txt")
    atoms = read_dumps(run.workdir / "atoms.txt")
    assert len(contacts) == len(atoms) == 3
    counts = [check_snapshot(c, a) for c, a in zip(contacts, atoms)]
    return f"{counts} contacts"


if __name__ == "__main__":
    pkdtest.main([contacts_sum_to_atom_forces_and_torques])
