"""fix hsdem against REBOUND: the same granular gas from identical initial
conditions, REBOUND with `collision line` and `collision_resolve hardsphere` (spins off: fix
hsdem with et = 1, smooth spheres), no gravity, a periodic box.

REBOUND's line detection finds the pairs whose straight paths touched during a step and resolves
each at its end-of-step positions, so it differs from an exact event-driven drift by O(dt): the
kinetic energies differ by 7e-5 (relative) at dt = 1e-3 and 2e-5 at 2e-4 (measured while writing
this test), and the collision counts agree exactly until chaos separates the trajectories (about
t = 1.5 here, some 3 collisions per sphere). The test compares up to t = 1 with dt = 1e-3:
collision counts equal within 1, kinetic energy within 3e-4.
"""

import sys
from pathlib import Path

import numpy as np
import rebound

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

N_SIDE, SPACING, RADIUS, EN = 5, 1.6, 0.5, 0.9
L = N_SIDE * SPACING
TIMES = [0.25, 0.5, 0.75, 1.0]


def initial_conditions():
    rng = np.random.default_rng(5)
    g = (np.arange(N_SIDE) + 0.5) * SPACING
    x = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    v = rng.normal(size=x.shape)
    v -= v.mean(0)
    return x, v


def run_rebound(x, v, dt):
    sim = rebound.Simulation()
    sim.integrator = "leapfrog"
    sim.gravity = "none"
    sim.collision = "line"
    sim.collision_resolve = "hardsphere"
    sim.boundary = "periodic"
    sim.root_size = L
    sim.N_root_x = sim.N_root_y = sim.N_root_z = 1
    sim.N_ghost_x = sim.N_ghost_y = sim.N_ghost_z = 1
    sim.coefficient_of_restitution = lambda s, speed: EN
    for xi, vi in zip(x, v):    # REBOUND's box is centred on the origin
        sim.add(m=1.0, r=RADIUS, x=xi[0] - L / 2, y=xi[1] - L / 2, z=xi[2] - L / 2,
                vx=vi[0], vy=vi[1], vz=vi[2])
    sim.dt = dt
    out = []
    for t in TIMES:
        sim.integrate(t)
        ke = sum(0.5 * p.m * (p.vx**2 + p.vy**2 + p.vz**2) for p in sim.particles)
        out.append((ke, sim.collisions_log_n))
    return out


def run_hsdem(x, v):
    rho = 1.0 / (np.pi / 6 * (2 * RADIUS) ** 3)
    data = ["pkddem gas for REBOUND", "", f"{len(x)} atoms", "1 atom types",
            f"0 {L!r} xlo xhi", f"0 {L!r} ylo yhi", f"0 {L!r} zlo zhi", "", "Atoms # sphere", ""]
    data += [f"{k + 1} 1 {2 * RADIUS!r} {rho!r} {float(a)!r} {float(b)!r} {float(c)!r}"
             for k, (a, b, c) in enumerate(x)]
    data += ["", "Velocities", ""]
    data += [f"{k + 1} {float(a)!r} {float(b)!r} {float(c)!r} 0 0 0" for k, (a, b, c) in enumerate(v)]
    deck = f"""units lj
atom_style sphere
atom_modify map array
boundary p p p
comm_modify vel yes
read_data gas.data
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem en {EN} et 1
timestep 0.005
compute ke all ke
thermo_style custom step time c_ke f_hs[1]
thermo_modify norm no format float %.17g
thermo 50
run {int(round(TIMES[-1] / 0.005))}
"""
    r = pkdtest.run(deck, "hsdem/rebound", files={"gas.data": "\n".join(data) + "\n"})
    rows = {}
    for line in r.output.splitlines():
        p = line.split()
        if len(p) == 4 and p[0].isdigit():
            rows[round(float(p[1]), 6)] = (float(p[2]), float(p[3]))
    return [rows[round(t, 6)] for t in TIMES]


def test_same_gas_as_rebound():
    x, v = initial_conditions()
    ours = run_hsdem(x, v)
    theirs = run_rebound(x, v, 1e-3)
    lines = []
    for t, (ke_a, n_a), (ke_b, n_b) in zip(TIMES, ours, theirs):
        rel = abs(ke_a - ke_b) / ke_b
        lines.append(f"t {t}: collisions {int(n_a)} / {n_b}, KE {ke_a:.6f} / {ke_b:.6f} ({rel:.1g})")
        assert abs(n_a - n_b) <= 1, lines[-1]
        assert rel < 3e-4, lines[-1]
    return "; ".join(lines)


if __name__ == "__main__":
    pkdtest.main([test_same_gas_as_rebound])
