"""The wheel's Python module runs ssdem as the README shows: in a fresh shell, with nothing set
(the venv's start-up hook, python/pkddem_site.py, loads the wheel's libmpi and puts the plugin
and the material files on their paths), and in a shell that sourced bin/pkddem-env."""

import os
import subprocess

import pkdtest

PYTHON = pkdtest.ROOT / ".venv" / "bin" / "python"

# The command docs/install.md promises to work in a fresh shell, exactly.
FRESH_SHELL_COMMAND = "from lammps import lammps; L = lammps(); L.command('pair_style ssdem')"

SCRIPT = r"""
from lammps import lammps

lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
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
    PAIR_COEFF
    fix 1 all nve/sphere
    timestep 2e-5
    run 400
''')
v = lmp.numpy.extract_atom("v")
print("PKD restitution", (v[1][0] - v[0][0]) / 0.2)
lmp.close()
"""
# en 0.7 and friction from the shipped material file: it is found only on LAMMPS_POTENTIALS
MATERIAL = "pair_coeff * * material pkddem.ssdem glass_beads kn 1e4 en 0.7"


def fresh_env(**extra):
    """What a new login shell has: no LD_LIBRARY_PATH, LAMMPS_PLUGIN_PATH or LAMMPS_POTENTIALS."""
    env = {"PATH": "/usr/local/bin:/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp"),
           "LANG": "C.UTF-8"}
    env.update(extra)
    return env


def run_python(code, env, name):
    work = pkdtest.WORK / name
    work.mkdir(parents=True, exist_ok=True)
    return subprocess.run([str(PYTHON), "-c", code], cwd=work, env=env, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)


def restitution(proc):
    assert proc.returncode == 0, proc.stdout + proc.stderr
    e = float(proc.stdout.split("PKD restitution")[1].split()[0])
    # h = tau/110 (tau = 2.3 ms): the integration error is below 0.1%; 1% is the bound
    err = pkdtest.assert_close(e, 0.7, 0.01, "restitution")
    return f"restitution {e:.5f} ({err:.1e} off)"


def fresh_shell_runs_the_documented_command():
    proc = run_python(FRESH_SHELL_COMMAND, fresh_env(), "python_fresh_command")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "Loaded 1 plugins from" in proc.stdout, proc.stdout
    # the control: without the hook the same fresh shell fails (libmpi.so.12 not found), so the
    # hook (and nothing left over in this environment) made it work
    bare = run_python(FRESH_SHELL_COMMAND, fresh_env(PKDDEM_SITE_HOOK="0"),
                      "python_fresh_command")
    assert bare.returncode != 0 and "libmpi.so.12" in bare.stderr, bare.stdout + bare.stderr
    return "works; without the hook: libmpi.so.12 not found"


def fresh_shell_runs_a_collision_with_a_material_file():
    proc = run_python(SCRIPT.replace("PAIR_COEFF", MATERIAL), fresh_env(), "python_fresh_collision")
    return restitution(proc)


def sourced_env_runs_a_collision():
    env = pkdtest.env()
    env.pop("LAMMPS_PLUGIN_PATH")    # bin/pkddem-env sets it
    code = SCRIPT.replace("PAIR_COEFF", "pair_coeff * * kn 1e4 en 0.7")
    proc = subprocess.run(["bash", "-c", f". '{pkdtest.ROOT}/bin/pkddem-env' && python -c \"$0\"",
                           code], env=env, capture_output=True, text=True, timeout=120)
    return restitution(proc)


def wrapper_keeps_a_plugin_path_that_names_a_build():
    """bin/lmp (bin/pkddem-env) adds this checkout's build/ to LAMMPS_PLUGIN_PATH only where the
    path names no folder holding a pkddem plugin: another build, named there to compare two,
    is the one loaded (with both, LAMMPS would keep the styles of the first folder)."""
    other = pkdtest.WORK / "plugin_path_other_build"
    plain = pkdtest.WORK / "plugin_path_no_plugin"
    for folder in (other, plain):
        folder.mkdir(parents=True, exist_ok=True)
    link = other / "pkddemplugin.so"
    link.unlink(missing_ok=True)
    link.symlink_to(pkdtest.PLUGIN.resolve())
    own = pkdtest.ROOT / "build"

    def loaded_from(plugin_path):
        env = pkdtest.env()
        env["LAMMPS_PLUGIN_PATH"] = plugin_path
        proc = subprocess.run([str(pkdtest.ROOT / "bin" / "lmp"), "-log", "none", "-nocite"],
                              input="units si\npair_style ssdem\n", env=env,
                              capture_output=True, text=True, timeout=120)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        return [line.split(" from ")[1].strip() for line in proc.stdout.splitlines()
                if line.startswith("Loaded ") and " from " in line
                and not line.startswith("Loaded 0")]

    got = loaded_from(f"{plain}:{other}")
    assert got == [str(other)], got
    got = loaded_from(str(plain))
    assert got == [str(own)], got
    return f"named build kept ({other.name}); otherwise {own} first"


if __name__ == "__main__":
    pkdtest.main([fresh_shell_runs_the_documented_command,
                  fresh_shell_runs_a_collision_with_a_material_file,
                  sourced_env_runs_a_collision,
                  wrapper_keeps_a_plugin_path_that_names_a_build])
