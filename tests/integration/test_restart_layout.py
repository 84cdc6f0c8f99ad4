#!/usr/bin/env python3
"""The bytes of pair_style ssdem's restart records, field by field: the layout that restart
files written by earlier builds have, and that this build must keep reading (the material's
keywords are made from the law's terms, core/ssdem_terms.h; a round trip through one build
would not see two of them change places), and of the contact histories that fix ssdem/state and
fix wall/pkd keep per atom (whose values are made from one table, core/ssdem_types.h)."""

import math
import struct

import pkdtest

# Every coefficient a different value, so that each one's place in the record is seen.
COEFFS = dict(kn=1234.5, kt=321.25, en=0.625, et=0.875, mus=0.3125, mur=0.046875,
              mut=0.0234375)

DECK = pkdtest.SPHERES_HEAD + """region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 2 box
create_atoms 1 single 0 0 0
create_atoms 2 single 0.05 0 0
set type * diameter 0.01 density 2500
pair_style ssdem overlap/warn 0.0375 overlap/error 0.4375 check no
pair_coeff 1 1 {coeffs} limit_damping
pair_coeff 2 2 kn 500.0
write_restart pair.restart
"""


def case_pair_record_fields_in_order():
    """Format 2: the mark and format number, overlap/warn, overlap/error, check, then per type
    pair I <= J setflag and, where set, kn kt en et mus mur mut and the limit_damping flag."""
    coeffs = " ".join(f"{k} {v!r}" for k, v in COEFFS.items())
    res = pkdtest.run(DECK.format(coeffs=coeffs), "restart_layout")
    data = (res.workdir / "pair.restart").read_bytes()
    mark = struct.pack("=di", -2026.1220, 2)
    assert data.count(mark) == 1, "the pair style's section has no format-2 mark"
    at = data.index(mark) + len(mark)
    warn, error, check = struct.unpack_from("=ddi", data, at)
    assert (warn, error, check) == (0.0375, 0.4375, 0), (warn, error, check)
    at += 8 + 8 + 4
    # type pair 1 1: given, every coefficient in order, then the flag
    (setflag,) = struct.unpack_from("=i", data, at)
    assert setflag == 1, setflag
    values = struct.unpack_from("=7d", data, at + 4)
    assert values == tuple(COEFFS.values()), f"{values} != {tuple(COEFFS.values())}"
    (flag,) = struct.unpack_from("=i", data, at + 4 + 7 * 8)
    assert flag == 1, f"limit_damping flag {flag}"
    at += 4 + 7 * 8 + 4
    # type pair 1 2: not given (mixed at init)
    (setflag,) = struct.unpack_from("=i", data, at)
    assert setflag == 0, setflag
    at += 4
    # type pair 2 2: kn 500, kt 2/7 kn, the defaults, no flag
    (setflag,) = struct.unpack_from("=i", data, at)
    values = struct.unpack_from("=7d", data, at + 4)
    (flag,) = struct.unpack_from("=i", data, at + 4 + 7 * 8)
    expected = (500.0, 2.0 / 7.0 * 500.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    assert (setflag, values, flag) == (1, expected, 0), (setflag, values, flag)
    return "kn kt en et mus mur mut and limit_damping at their places"


# Two spheres that touch, sliding past each other (no integrator: they keep their places and
# velocities), and a third one on a plane wall, sliding on it against a tiny wall mus.
STEPS, DT, VSLIDE = 20, 1.0e-6, 0.01
HISTORY_DECK = pkdtest.SPHERES_HEAD + f"""region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 1 box
create_atoms 1 single 0 0 0.05
create_atoms 1 single 0.0099 0 0.05
create_atoms 1 single 0.05 0.05 0.0049
set type 1 diameter 0.01 density 2500
velocity all set 0 0 0
set atom 2 vx 0 vy {VSLIDE} vz 0
set atom 3 vx {VSLIDE} vy 0 vz 0
pair_style ssdem
pair_coeff * * kn 1e4 en 0.5 mus 1.0
fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1 mus 1e-6
timestep {DT}
run {STEPS}
write_restart history.restart
"""
RESTART_MARK = -2026.1220


def case_contact_history_values_in_order():
    """A contact's 9 doubles, as earlier builds wrote them: spring (3), normal (3), age,
    sqrt(reduced mass), slipping; after the partner's ID in fix ssdem/state's entries, after
    the mark in fix wall/pkd's records."""
    res = pkdtest.run(HISTORY_DECK, "restart_layout_history")
    data = (res.workdir / "history.restart").read_bytes()
    age = 0.0
    for _ in range(STEPS):
        age += DT
    mass = 2500.0 * math.pi / 6.0 * 0.01 ** 3
    pairs, walls = 0, 0
    pattern = struct.pack("=d", age)
    at = data.find(pattern)
    while at >= 0:
        if at >= 7 * 8:
            before, *values = struct.unpack_from("=10d", data, at - 7 * 8)
            spring, normal = values[0:3], values[3:6]
            sqrt_mu, slipping = values[7], values[8]
            if before in (1.0, 2.0) and abs(normal[0]) > 1.0 - 1e-12:
                # the pair: sticking (mus 1), its spring along the sliding velocity (y)
                pkdtest.assert_close(abs(spring[1]), STEPS * DT * VSLIDE, 1e-9, "pair spring")
                assert spring[0] == 0.0 and spring[2] == 0.0, spring
                assert normal[1] == 0.0 and normal[2] == 0.0, normal
                pkdtest.assert_close(sqrt_mu, math.sqrt(mass / 2.0), 1e-12, "pair sqrt(mu)")
                assert slipping == 0.0, slipping
                pairs += 1
            elif before == RESTART_MARK and abs(normal[2]) > 1.0 - 1e-12:
                # the wall: sliding (mus 1e-6), its spring along x
                assert spring[0] != 0.0 and spring[1] == 0.0 and spring[2] == 0.0, spring
                assert normal[0] == 0.0 and normal[1] == 0.0, normal
                pkdtest.assert_close(sqrt_mu, math.sqrt(mass), 1e-12, "wall sqrt(mu)")
                assert slipping == 1.0, slipping
                walls += 1
        at = data.find(pattern, at + 1)
    # the pair's history is kept by both atoms (newton on), the wall's by atom 3
    assert (pairs, walls) == (2, 1), f"found {pairs} pair and {walls} wall histories laid out " \
        f"as spring, normal, age {age!r}, sqrt(mu), slipping (expected 2 and 1)"
    return "spring, normal, age, sqrt(mu), slipping at their places (pair and wall records)"


if __name__ == "__main__":
    pkdtest.main([case_pair_record_fields_in_order, case_contact_history_values_in_order])
