"""Stress battery (stress_battery.py) of pair_style ssdem: two spheres of diameter 1 and
density 1, kn 1e4 (lj units), and 1 cm spheres at 300 m/s (si units).
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import stress_battery  # noqa: E402
from stress_battery import (  # noqa: E402
    INF, INF_ATOM, NAN_ATOM, OUT_OF_RANGE, SI_MASS, Case, all_of, atoms_count, dump,
    energy_kept, momentum_kept, not_a_number, unmoved, velocity_of)

# --------------------------------------------------------------------------------------------
# pair_style ssdem: two spheres of diameter 1 and density 1 (m = pi/6), kn 1e4, lj units

SS_MASS = math.pi / 6.0
SS_TAU = math.pi * math.sqrt(SS_MASS / 2.0 / 1.0e4)      # 0.0161, en = 1

SS_TWO = """\
create_atoms 1 single -0.6 0 0
create_atoms 1 single 0.6 0 0
set type 1 diameter 1.0
set type 1 density 1.0
group a1 id 1
group a2 id 2
velocity a1 set 0.5 0 0
velocity a2 set -0.5 0 0
"""


def ss_deck(atoms=SS_TWO, style="", coeff="kn 1e4", dt=SS_TAU / 50, steps=800, extra="",
            box=3, units="lj"):
    return (f"units {units}\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\n{atoms}pair_style ssdem {style}\npair_coeff * * {coeff}\n"
            f"fix move all nve/sphere\ntimestep {dt!r}\n{extra}"
            f"thermo_style custom step atoms ke pe\nthermo 100\n{dump('init')}run {steps}\n"
            f"{dump('final')}")


def two_at(d, v=0.0, diam=(1.0, 1.0)):
    """Two spheres on the x axis, d apart, approaching at v each."""
    return (f"create_atoms 1 single {-d / 2!r} 0 0\ncreate_atoms 1 single {d / 2!r} 0 0\n"
            f"set atom 1 diameter {diam[0]!r}\nset atom 2 diameter {diam[1]!r}\n"
            f"set type 1 density 1.0\ngroup a1 id 1\ngroup a2 id 2\n"
            f"velocity a1 set {v!r} 0 0\nvelocity a2 set {-v!r} 0 0\n")


# a 300 m/s head-on impact of 1 cm glass-like spheres (si): kn 1e8 keeps the overlap at
# 600 sqrt(mu/kn) = 1.5e-3 m, tau = 2.5e-6 s, h = tau/50; (v h = 1.5e-5 << 0.1 s_min)
SI_TAU = math.pi * math.sqrt(SI_MASS / 2.0 / 1.0e8)
SI_TAU_EN = pkdtest.contact_time(1.0e8, 0.5, SI_MASS / 2.0)
SI_IMPACT = """\
create_atoms 1 single -0.0055 0 0
create_atoms 1 single 0.0055 0 0
set type 1 diameter 0.01
set type 1 density 2500
group a1 id 1
group a2 id 2
velocity a1 set 300 0 0
velocity a2 set -300 0 0
"""

# two spheres pressed together by a constant force (a lasting contact, older than tau), the
# first spinning about z: rolling and twisting friction act
SS_PRESSED = SS_TWO.replace("velocity a1 set 0.5 0 0",
                            "velocity a1 set 0 0 0\nset atom 1 omega 0 0 5") \
    .replace("velocity a2 set -0.5 0 0", "velocity a2 set 0 0 0") \
    .replace("create_atoms 1 single -0.6 0 0", "create_atoms 1 single -0.499 0 0") \
    .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.499 0 0") + \
    "fix push1 a1 addforce 1.0 0 0\nfix push2 a2 addforce -1.0 0 0\n"

SSDEM_CASES = [
    # values that are not numbers, or not finite
    Case("ss_kn_inf_literal", "ssdem", ss_deck(coeff="kn inf"),
         error=[r"pair_coeff \* \* kn inf", not_a_number("inf")]),
    Case("ss_kn_1e400", "ssdem", ss_deck(coeff="kn 1e400"),
         error=[r"pair_coeff \* \* kn 1e400", OUT_OF_RANGE]),
    Case("ss_kt_nan_literal", "ssdem", ss_deck(coeff="kn 1e4 kt nan"),
         error=[r"pair_coeff \* \* kn 1e4 kt nan", not_a_number("nan")]),
    Case("ss_mus_inf_variable", "ssdem", ss_deck(coeff="kn 1e4 mus ${inf}", extra="") .replace(
        "pair_style ssdem", INF + "pair_style ssdem"),
         error=[r"pair_coeff \* \* kn 1e4 mus \$\{inf\}", not_a_number("inf")]),
    Case("ss_et_minus_inf", "ssdem", ss_deck(coeff="kn 1e4 et -inf"),
         error=[r"et -inf", not_a_number("-inf")]),
    Case("ss_overlap_warn_nan", "ssdem", ss_deck(style="overlap/warn nan"),
         error=[r"pair_style ssdem overlap/warn nan", not_a_number("nan")]),
    Case("ss_overlap_error_inf", "ssdem", ss_deck(style="overlap/error inf"),
         error=[r"pair_style ssdem overlap/error inf", not_a_number("inf")]),
    Case("ss_overlap_error_zero", "ssdem", ss_deck(style="overlap/error 0"),
         error=[r"Pair style ssdem: overlap/error must lie in \(0,1\], not 0"]),
    Case("ss_overlap_warn_zero", "ssdem", ss_deck(style="overlap/warn 0"),
         error=[r"Pair style ssdem: overlap/warn must lie in \(0,1\], not 0"]),
    # huge and tiny coefficients
    Case("ss_kn_huge", "ssdem", ss_deck(coeff="kn 1e300"),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"kn 1e\+300"]),
    Case("ss_kn_tiny", "ssdem", ss_deck(coeff="kn 1e-300", steps=2000),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error",
                r"kn 1e-300 is too soft"]),
    Case("ss_kt_huge_sliding", "ssdem", ss_deck(
        atoms=SS_TWO.replace("velocity a1 set 0.5 0 0", "velocity a1 set 0.5 0.3 0")
        .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.6 0.2 0"),
        coeff="kn 1e4 kt 1e300 mus 0.5"),
         check=momentum_kept(1e-13),
         note="the Coulomb cap bounds a stiff tangential spring's force"),
    Case("ss_mus_huge", "ssdem", ss_deck(
        atoms=SS_TWO.replace("velocity a1 set 0.5 0 0", "velocity a1 set 0.5 0.3 0")
        .replace("create_atoms 1 single 0.6 0 0", "create_atoms 1 single 0.6 0.2 0"),
        coeff="kn 1e4 mus 1e300"), check=momentum_kept(1e-13)),
    Case("ss_mur_mut_huge_pressed", "ssdem", ss_deck(
        atoms=SS_PRESSED, coeff="kn 1e4 mus 0.5 mur 1e300 mut 1e300", steps=500),
         check=momentum_kept(1e-13)),
    Case("ss_en_tiny", "ssdem", ss_deck(coeff="kn 1e4 en 1e-300"),
         check=momentum_kept(1e-13), note="overdamped: zeta -> 1, tau stays finite"),
    # timesteps from tau/200 to tau/2, an elastic head-on bounce (en = 1): energy
    Case("ss_h_tau_over_200", "ssdem", ss_deck(dt=SS_TAU / 200, steps=3200),
         check=all_of(momentum_kept(1e-13), energy_kept(1e-4))),
    Case("ss_h_tau_over_50", "ssdem", ss_deck(dt=SS_TAU / 50, steps=800),
         check=all_of(momentum_kept(1e-13), energy_kept(1e-3))),
    Case("ss_h_tau_over_10", "ssdem", ss_deck(dt=SS_TAU / 10, steps=160),
         warn=[r"Pair style ssdem: timestep \S+ exceeds tau/20"],
         check=all_of(momentum_kept(1e-13), energy_kept(2e-2))),
    Case("ss_h_just_above_tau_over_5", "ssdem", ss_deck(dt=SS_TAU / 5 * 1.001, steps=40),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"types 1 1"]),
    Case("ss_h_tau_over_2", "ssdem", ss_deck(dt=SS_TAU / 2, steps=16),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"tau/50"]),
    Case("ss_h_tau_over_2_check_no", "ssdem", ss_deck(style="check no", dt=SS_TAU / 2, steps=16),
         check=momentum_kept(1e-13),
         note="leapfrog stays stable up to omega h = 2; h = tau/2 is omega h = pi/2"),
    Case("ss_h_zero", "ssdem", ss_deck(dt=0.0, steps=10), check=unmoved()),
    # 300 m/s head-on (si): a finite bounce at en 0.5, momentum kept, rebound en * 300
    Case("ss_impact_300", "ssdem", ss_deck(atoms=SI_IMPACT, coeff="kn 1e8 en 0.5", units="si",
                                           box=0.1, dt=SI_TAU_EN / 50, steps=400),
         check=all_of(momentum_kept(1e-13), velocity_of(1, "vx", -150.0, 0.01))),
    Case("ss_impact_300_coarse", "ssdem", ss_deck(atoms=SI_IMPACT, coeff="kn 1e5", units="si",
                                                  box=0.1, dt=2e-6, steps=50),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error",
                r"kn 1e\+05 is too soft"], warn=[r"v_max = 300"]),
    # coincident and touching spheres
    Case("ss_coincident", "ssdem", ss_deck(atoms=two_at(0.0)),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error"]),
    Case("ss_coincident_check_no", "ssdem",
         ss_deck(atoms=two_at(0.0), style="check no overlap/warn 1 overlap/error 1"),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error 1"]),
    Case("ss_three_coincident", "ssdem", ss_deck(
        atoms=two_at(0.0) + "create_atoms 1 single 0 0 0\nset atom 3 diameter 1.0 density 1.0\n"),
         error=[r"Pair style ssdem: atoms \d and \d overlap", r"overlap/error"]),
    Case("ss_nearly_coincident", "ssdem", ss_deck(atoms=two_at(1e-300)),
         error=[r"Pair style ssdem: atoms 1 and 2 overlap", r"overlap/error"]),
    Case("ss_touching_at_rest", "ssdem", ss_deck(atoms=two_at(1.0)), check=unmoved()),
    # radii
    Case("ss_zero_radius", "ssdem", ss_deck(atoms=two_at(0.8, 0.1, diam=(1.0, 0.0))),
         error=[r"Fix nve/sphere requires extended particles"]),
    Case("ss_zero_radius_nve", "ssdem", ss_deck(atoms=two_at(0.8, 0.1, diam=(1.0, 0.0)))
         .replace("nve/sphere", "nve"), check=momentum_kept(1e-13),
         note="a point inside a sphere: the contact law's limit of a vanishing radius"),
    Case("ss_huge_radius_alone", "ssdem", ss_deck(
        atoms="create_atoms 1 single 0 0 0\nset atom 1 diameter 1e6 density 1.0\n"
              "velocity all set 1 0 0\n", box=1e7, steps=10),
         check=momentum_kept(1e-15)),
    Case("ss_huge_radius_contact", "ssdem", ss_deck(
        atoms=two_at(5.0e5 + 0.5 - 1e-3, 0.0, diam=(1e6, 1.0)), box=1e7, steps=10),
         check=momentum_kept(1e-13), note="the pair's reduced mass is the small sphere's"),
    Case("ss_radius_ratio_1e3", "ssdem", ss_deck(atoms=two_at(0.5006, 0.0, diam=(1.0, 1e-3))),
         error=[r"Pair style ssdem: timestep \S+ exceeds tau/5", r"types 1 1"]),
    # not finite velocities and positions (atom-style variables make NaN and inf)
    Case("ss_nan_velocity", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 1 vx v_nan\n"),
         error=[r"Pair style ssdem: atom 1 has a velocity or spin that is not finite"]),
    Case("ss_inf_velocity", "ssdem", ss_deck(extra=INF_ATOM + "set atom 2 vy v_infa\n"),
         error=[r"Pair style ssdem: atom 2 has a velocity or spin that is not finite"]),
    Case("ss_nan_position", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 1 x v_nan\n"),
         error=[r"Non-numeric atom coords"], note="LAMMPS's own check, at the setup"),
    # N = 0 and N = 1
    Case("ss_no_atoms", "ssdem", ss_deck(atoms="", steps=10), check=atoms_count(0)),
    Case("ss_one_atom", "ssdem", ss_deck(atoms="create_atoms 1 single 0 0 0\n"
                                               "set atom 1 diameter 1 density 1\n"
                                               "velocity all set 0.1 0 0\n", steps=10),
         check=momentum_kept(0.0)),
    # on 2 ranks: the errors found on one rank end the job cleanly
    Case("ss_coincident_2ranks", "ssdem", ss_deck(atoms=two_at(0.0).replace(
        "create_atoms 1 single 0.0 0 0\ncreate_atoms 1 single 0.0 0 0",
        "create_atoms 1 single 0.001 0 0\ncreate_atoms 1 single 0.001 0 0")),
         error=[r"atoms 1 and 2 overlap", r"overlap/error"], nprocs=2),
    Case("ss_nan_velocity_2ranks", "ssdem", ss_deck(extra=NAN_ATOM + "set atom 2 vx v_nan\n"),
         error=[r"Pair style ssdem: atom 2 has a velocity or spin that is not finite"],
         nprocs=2),
]


if __name__ == "__main__":
    stress_battery.main("ssdem", SSDEM_CASES)
