"""The wheel's Python module loads the plugin and runs ssdem, exactly as the README shows:
in a shell that sourced bin/pkddem-env."""

import subprocess

import pkdtest

SCRIPT = r"""
import os
from lammps import lammps

lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
lmp.command("plugin load " + os.environ["PKDDEM_PLUGIN"])
lmp.commands_string('''
    units si
    atom_style sphere
    atom_modify map array
    comm_modify vel yes
    region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
    create_box 1 box
    create_atoms 1 single -0.0101 0 0
    create_atoms 1 single 0.0101 0 0
    set atom * diameter 0.02 density 2500
    set atom 1 vx 0.1
    set atom 2 vx -0.1
    pair_style ssdem
    pair_coeff * * kn 1e4 en 0.7
    fix 1 all nve/sphere
    timestep 2e-5
    run 400
''')
v = lmp.numpy.extract_atom("v")
print("PKD restitution", (v[1][0] - v[0][0]) / 0.2)
lmp.close()
"""


def python_module_runs_a_collision():
    env = pkdtest.env()
    env["PKDDEM_PLUGIN"] = str(pkdtest.PLUGIN)
    env.pop("LAMMPS_PLUGIN_PATH")    # the module must load the plugin by itself
    proc = subprocess.run(["bash", "-c", f". '{pkdtest.ROOT}/bin/pkddem-env' && python -c \"$0\"",
                           SCRIPT], env=env, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    restitution = float(proc.stdout.split("PKD restitution")[1].split()[0])
    # h = tau/110 (tau = 2.3 ms): the integration error is below 0.1%; 1% is the bound
    err = pkdtest.assert_close(restitution, 0.7, 0.01, "restitution")
    return f"restitution {restitution:.5f} ({err:.1e} off)"


if __name__ == "__main__":
    pkdtest.main([python_module_runs_a_collision])
