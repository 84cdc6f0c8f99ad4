#!/usr/bin/env python3
"""The bytes of pair_style ssdem's restart records, field by field: the layout that restart
files written by earlier builds have, and that this build must keep reading (the material's
keywords are made from the law's terms, core/ssdem_terms.h; a round trip through one build
would not see two of them change places)."""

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


if __name__ == "__main__":
    pkdtest.main([case_pair_record_fields_in_order])
