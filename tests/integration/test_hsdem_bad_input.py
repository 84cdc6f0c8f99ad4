"""Malformed fix hsdem commands fail with an ERROR naming what is wrong.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import HEAD  # noqa: E402

BAD = HEAD.format(boundary="f f f", lo=-5, hi=5) + """\
create_atoms 1 single 0 0 0
set group all diameter 1.0
set group all mass 1.0
fix hs all hsdem {args}
run 1
"""
BAD_CASES = [
    ("en_above_one", "en 1.5", ["en", "1.5"]),
    ("en_negative", "en -0.1", ["en", "-0.1"]),
    ("et_below", "et -2", ["et", "-2"]),
    ("en_word", "en soft", ["soft"]),
    ("outcome_unknown", "outcome stick", ["outcome", "stick"]),
    ("merge_escape_no_f", "outcome merge/escape", ["merge/escape"]),
    ("merge_escape_negative", "outcome merge/escape -1", ["merge/escape", "-1"]),
    ("overlap_unknown", "overlap push", ["overlap", "push"]),
    ("collapse_zero", "collapse 0", ["collapse", "0"]),
    ("unknown_keyword", "restitution 0.5", ["restitution"]),
    ("missing_value", "en", ["en", "value"]),
    ("G_negative", "G -3", ["G", "-3"]),
    ("walls_missing_fix", "walls nosuch", ["walls", "nosuch"]),
    ("walls_not_a_wall", "walls", ["walls"]),
    ("log_unwritable", "log /nonexistent/dir/events.log", ["log", "/nonexistent/dir"]),
]


def test_malformed_commands_fail_with_message():
    cases = [(n, BAD.format(args=a), e) for n, a, e in BAD_CASES]
    cases.append(("walls_wrong_style", BAD.replace("fix hs all", "fix push all setforce 0 0 0\nfix hs all")
                  .format(args="walls push"), ["push", "wall/pkd"]))
    cases.append(("atomic_style", BAD.replace("atom_style sphere", "atom_style atomic")
                  .replace("set group all diameter 1.0\nset group all mass 1.0\n", "mass 1 1.0\n")
                  .format(args=""), ["sphere"]))
    cases.append(("metal_merge_escape_no_G", BAD.replace("units lj", "units metal")
                  .format(args="outcome merge/escape 1"), ["G"]))
    overlap = BAD.replace("create_atoms 1 single 0 0 0",
                          "create_atoms 1 single 0 0 0\ncreate_atoms 1 single 0.5 0 0")
    cases.append(("overlap_error", overlap.format(args=""), ["overlap", "1", "2"]))
    assert len(cases) >= 10
    pkdtest.malformed_decks_fail(cases, "hsdem/bad")
    return f"{len(cases)} malformed commands each failed with a message"


if __name__ == "__main__":
    pkdtest.main([test_malformed_commands_fail_with_message])
