"""fix hsdem's collisions in real decks: two bodies against the formulas of hard_sphere.h,
worked here in numpy, with their conservation; Newton's cradle; tunnelling.

The formulas (seed, "HSDEM: Collision Resolution"): r = x2 - x1, n = r/|r|, v = v2 - v1,
s1 = R1 n, s2 = -R2 n, sigma_i = w_i x s_i, u = v + sigma_2 - sigma_1, u_n = (u.n) n,
u_t = u - u_n, beta = 2/7, I_i = 2/5 m_i R_i^2, mu = m1 m2 / M:
  v1' = v1 + m2/M [(1 + en) u_n + beta (1 - et) u_t],   v2' = v2 - m1/M [...],
  w1' = w1 + beta mu/I1 (1 - et) (s1 x u),            w2' = w2 - beta mu/I2 (1 - et) (s2 x u).
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import DUMP, HEAD, final_rows, two_body_deck  # noqa: E402

BETA = 2.0 / 7.0


def seed_bounce(x1, x2, v1, v2, w1, w2, m1, m2, R1, R2, en, et):
    r = x2 - x1
    n = r / np.linalg.norm(r)
    s1, s2 = R1 * n, -R2 * n
    u = (v2 - v1) + np.cross(w2, s2) - np.cross(w1, s1)
    un = u.dot(n) * n
    ut = u - un
    M, mu = m1 + m2, m1 * m2 / (m1 + m2)
    I1, I2 = 0.4 * m1 * R1**2, 0.4 * m2 * R2**2
    J = (1 + en) * un + BETA * (1 - et) * ut
    return (v1 + m2 / M * J, v2 - m1 / M * J,
            w1 + BETA * mu / I1 * (1 - et) * np.cross(s1, u),
            w2 - BETA * mu / I2 * (1 - et) * np.cross(s2, u))


def contact_time(x1, x2, v1, v2, d):
    r, v = x2 - x1, v2 - v1
    a, b, c = v.dot(v), r.dot(v), r.dot(r) - d * d
    return (-b - math.sqrt(b * b - a * c)) / a


def test_two_body_against_seed_formulas():
    """Oblique collisions of unequal spheres with spins, for en, et over their ranges: final
    velocities and spins equal the seed's formulas to 1e-12 relative (a dozen flops of
    round-off on O(1) numbers), positions are the straight flights before and after the
    contact time from the quadratic."""
    x1, x2 = np.array([0.0, 0.0, 0.0]), np.array([3.0, 0.7, -0.4])
    v1, v2 = np.array([1.2, 0.1, 0.0]), np.array([-0.8, -0.3, 0.2])
    w1, w2 = np.array([0.5, -1.0, 2.0]), np.array([-1.5, 0.3, 0.8])
    m1, m2, R1, R2 = 1.3, 0.7, 0.6, 0.45
    dt, steps = 0.01, 300
    T = dt * steps
    worst = 0.0
    for en, et in ((1.0, 1.0), (0.8, 0.5), (0.5, 0.0), (1.0, -1.0), (0.3, -0.6)):
        r = pkdtest.run(two_body_deck([(x1, v1, w1, m1, R1), (x2, v2, w2, m2, R2)], en, et,
                                      steps, dt), f"hsdem/two_body_{en}_{et}")
        assert r["collisions"] == 1, f"en {en} et {et}: {r['collisions']} collisions"
        a = final_rows(r)
        tc = contact_time(x1, x2, v1, v2, R1 + R2)
        xa, xb = x1 + v1 * tc, x2 + v2 * tc
        V1, V2, W1, W2 = seed_bounce(xa, xb, v1, v2, w1, w2, m1, m2, R1, R2, en, et)
        for got, want in ((a[1]["v"], V1), (a[2]["v"], V2), (a[1]["w"], W1), (a[2]["w"], W2),
                          (a[1]["x"], xa + V1 * (T - tc)), (a[2]["x"], xb + V2 * (T - tc))):
            err = np.abs(got - want).max() / max(1.0, np.abs(want).max())
            worst = max(worst, err)
            assert err < 1e-12, f"en {en} et {et}: {got} vs {want} ({err:.3g})"
        # conservation: momentum; angular momentum about an arbitrary point
        P0 = m1 * v1 + m2 * v2
        P1 = a[1]["m"] * a[1]["v"] + a[2]["m"] * a[2]["v"]
        q = np.array([0.3, -2.0, 5.0])
        L = lambda x, v, w, m, R: m * np.cross(x - q, v) + 0.4 * m * R * R * w
        L0 = L(x1, v1, w1, m1, R1) + L(x2, v2, w2, m2, R2)
        L1 = sum(L(a[k]["x"], a[k]["v"], a[k]["w"], a[k]["m"], a[k]["R"]) for k in (1, 2))
        assert np.abs(P1 - P0).max() < 1e-13, f"momentum {P1 - P0}"
        assert np.abs(L1 - L0).max() < 1e-12, f"angular momentum {L1 - L0}"
        if en == 1.0 and abs(et) == 1.0:
            K = lambda v, w, m, R: 0.5 * m * v.dot(v) + 0.2 * m * R * R * w.dot(w)
            K0 = K(v1, w1, m1, R1) + K(v2, w2, m2, R2)
            K1 = sum(K(a[k]["v"], a[k]["w"], a[k]["m"], a[k]["R"]) for k in (1, 2))
            pkdtest.assert_close(K1, K0, 1e-13, f"kinetic energy en 1 et {et}")
    return f"5 (en, et) pairs; largest deviation {worst:.2g}"


def cradle_deck(n, nprocs_split=False):
    lines = [HEAD.format(boundary="f f f", lo=-2, hi=2 * n + 4)]
    for k in range(n):
        lines.append(f"create_atoms 1 single {2.0 * k!r} 0 0\n")
    lines.append("set group all diameter 2.0\nset group all mass 1.0\n"
                 "velocity all set 0 0 0\ngroup first id 1\nvelocity first set 1.0 0 0\n"
                 "neighbor 0.5 bin\nneigh_modify delay 0 every 1 check yes\n"
                 "fix hs all hsdem en 1 et 1\ntimestep 0.1\nrun 20\n"
                 'print "PKD collisions $(f_hs[1])"\n' + DUMP.format(name="final"))
    return "".join(lines)


def test_newtons_cradle():
    """Five equal spheres touching in a row, the first moving at 1: elastic collisions pass the
    velocity down the row in four zero-time events; the last leaves at 1, the others rest."""
    notes = []
    for nprocs in (1, 2):
        r = pkdtest.run(cradle_deck(5), f"hsdem/cradle_np{nprocs}", nprocs=nprocs)
        a = final_rows(r)
        for k in range(1, 5):
            assert np.abs(a[k]["v"]).max() < 1e-12, f"np {nprocs}: sphere {k} moves {a[k]['v']}"
        assert abs(a[5]["v"][0] - 1.0) < 1e-12, f"np {nprocs}: last sphere {a[5]['v']}"
        notes.append(f"np {nprocs}: {int(r['collisions'])} collisions")
    return ", ".join(notes)


def test_tunnelling_pair_collides():
    """Two spheres of diameter 0.2 closing at 6 per unit time with h = 0.1: they would pass
    through each other (0.6 per step against a contact distance of 0.2) under a soft contact
    law's step; here they collide and separate. The skin must cover a step's motion: with a too
    small skin the run stops with an ERROR naming the skin needed."""
    deck = lambda skin: (HEAD.format(boundary="f f f", lo=-10, hi=10) +
                         "create_atoms 1 single -1.05 0 0\ncreate_atoms 1 single 1.05 0 0\n"
                         "set group all diameter 0.2\nset group all mass 1.0\n"
                         "group a id 1\ngroup b id 2\nvelocity a set 3 0 0\nvelocity b set -3 0 0\n"
                         f"neighbor {skin} bin\nneigh_modify delay 0 every 1 check yes\n"
                         "fix hs all hsdem\ntimestep 0.1\nrun 10\n"
                         'print "PKD collisions $(f_hs[1])"\n' + DUMP.format(name="final"))
    r = pkdtest.run(deck(0.7), "hsdem/tunnel")
    a = final_rows(r)
    assert r["collisions"] == 1
    assert a[1]["v"][0] == -3.0 and a[2]["v"][0] == 3.0, (a[1]["v"], a[2]["v"])
    assert a[1]["x"][0] < a[2]["x"][0], "they passed through each other"
    bad = pkdtest.run(deck(0.3), "hsdem/tunnel_small_skin", check=False)
    msg = bad.error_text() or ""
    assert bad.returncode != 0 and "skin" in msg and "0.6" in msg, msg or bad.output[-800:]
    return "bounced at full speed; small skin refused: " + msg[:120]


if __name__ == "__main__":
    pkdtest.main([test_two_body_against_seed_formulas, test_newtons_cradle,
                  test_tunnelling_pair_collides])
