"""docs/accuracy.md's tables of the stress battery hold its cases as they are now: the cases of
test_stress_ssdem.py, test_stress_wall.py, test_stress_hsdem.py and test_stress_gravity.py
(stress_battery.py). `python test_stress_docs.py --doc` prints the tables to paste there.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import stress_battery  # noqa: E402
import test_stress_gravity  # noqa: E402
import test_stress_hsdem  # noqa: E402
import test_stress_ssdem  # noqa: E402
import test_stress_wall  # noqa: E402

STYLE_CASES = {"pair_style ssdem": test_stress_ssdem.SSDEM_CASES,
               "fix wall/pkd": test_stress_wall.WALL_CASES,
               "fix hsdem": test_stress_hsdem.HSDEM_CASES,
               "fix gravity/tree": test_stress_gravity.GRAVITY_CASES}
ALL_CASES = [c for cases in STYLE_CASES.values() for c in cases]


def doc_table():
    """The docs/accuracy.md table of the cases (python test_stress_docs.py --doc)."""
    out = []
    for title, cases in STYLE_CASES.items():
        out += stress_battery.style_table(title, cases)
    return "\n".join(out)


def test_accuracy_page_lists_these_cases():
    """docs/accuracy.md's extreme section holds the tables as doc_table() writes them now."""
    page = (pkdtest.ROOT / "docs" / "accuracy.md").read_text()
    section = page.split("<!-- section: extreme")[1].split("<!-- end section: extreme")[0]
    assert doc_table() in section, ("docs/accuracy.md's tables differ from the cases: paste "
                                    "'python tests/integration/test_stress_docs.py --doc' there")
    return f"{len(ALL_CASES)} cases in docs/accuracy.md"


if __name__ == "__main__":
    if "--doc" in sys.argv:
        print(doc_table())
        sys.exit(0)
    # the cases of all four files run in WORK/stress/NAME: one name, one case
    names = {c.name for c in ALL_CASES}
    assert len(names) == len(ALL_CASES), "two cases share a name"
    pkdtest.main([test_accuracy_page_lists_these_cases])
