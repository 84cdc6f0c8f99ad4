"""The style pages (docs/pair_ssdem.md, fix_wall_pkd.md, fix_hsdem.md, fix_gravity_tree.md,
compute_wall_pkd_atom.md) and the parsers cannot drift apart.

1. Keywords: the Syntax section of each page lists its keywords as nested bullets under a
   labelled bullet ("* `pair_coeff` keywords ...:" then "  * `kn K` = ..."; the keywords of a
   bullet are the first words of the code spans before its " = "). A deck with a bogus keyword
   makes each parser's unknown-keyword ERROR name its valid keywords ("valid keywords: a, b",
   written from the parser's own table); the page's list and the ERROR's must be the same set,
   both ways. Covered: pair_style ssdem, pair_coeff ssdem, fix wall/pkd's types, its keywords
   (inline and in a wall file) and its stl keywords, fix hsdem, fix gravity/tree.
2. What the pages' "Mixing, shift, table, tail correction, restart, rRESPA info" and "Restart,
   fix_modify, output, run start/stop, minimize info" sections call an ERROR is one (pair_modify
   mix and tail, run_style respa, fix_modify energy/virial where the fix has none), and what
   they call supported runs (pair_modify shift; fix_modify energy with minimize).
3. The pages are ASCII, and have LAMMPS's sections (Syntax, Examples, Description, the
   restart/fix_modify/... section (a compute's: Output info), Restrictions, Related commands,
   Default).
"""

import re
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

DOCS = pkdtest.ROOT / "docs"
PAGES = {
    "pair_ssdem.md": "## Mixing, shift, table, tail correction, restart, rRESPA info",
    "fix_wall_pkd.md": "## Restart, fix_modify, output, run start/stop, minimize info",
    "fix_hsdem.md": "## Restart, fix_modify, output, run start/stop, minimize info",
    "fix_gravity_tree.md": "## Restart, fix_modify, output, run start/stop, minimize info",
    "compute_wall_pkd_atom.md": "## Output info",
}
COMMON_SECTIONS = ["## Syntax", "## Examples", "## Description", "## Restrictions",
                   "## Related commands", "## Default"]

_LABEL = re.compile(r"^\* (.*?)(?: \(|:| =)")
_CODE = re.compile(r"`([^`]*)`")
_VALID = re.compile(r"valid (?:keywords|wall types): ((?:[\w/.-]+, )*[\w/.-]+)")


def syntax_groups(page):
    """{label: [keywords]} from the page's Syntax section: each top-level bullet's label (its
    text before ' (', ':' or ' =', without backticks) and the keywords of its nested bullets."""
    text = (DOCS / page).read_text()
    section = text.split("## Syntax", 1)[1].split("\n## ", 1)[0]
    groups, label = {}, None
    for line in section.splitlines():
        if line.startswith("* "):
            match = _LABEL.match(line)
            label = match.group(1).replace("`", "") if match else line[2:].replace("`", "")
            groups[label] = []
        elif line.startswith("  * ") and label is not None:
            head = line[4:].split(" = ", 1)[0]
            groups[label] += [span.split()[0] for span in _CODE.findall(head) if span.split()]
    return groups


def group(page, label):
    groups = syntax_groups(page)
    if label not in groups:
        raise AssertionError(f"{page}: no '{label}' bullet in Syntax (found {sorted(groups)})")
    if not groups[label]:
        raise AssertionError(f"{page}: the '{label}' bullet lists no keywords")
    return groups[label]


# one sphere in an open box, pair ssdem: each case appends (or replaces) one bad line
DECK = pkdtest.SPHERES_HEAD + """region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
set type 1 diameter 0.1 density 1000
{pair_style}
pair_coeff * * kn 1e4
{extra}
fix 1 all nve/sphere
timestep 1e-5
run 0
"""


def error_list(name, pair_style="pair_style ssdem", extra="", files=None):
    """The keywords the ERROR of the deck names after 'valid keywords:' (or 'valid wall
    types:'), as a list."""
    r = pkdtest.run(DECK.format(pair_style=pair_style, extra=extra), f"docs/{name}",
                    check=False, files=files, timeout=60)
    msg = r.error_text()
    if r.returncode == 0 or msg is None:
        raise AssertionError(f"{name}: the bogus keyword was not an ERROR:\n{r.output[-1500:]}")
    match = _VALID.search(msg)
    if not match:
        raise AssertionError(f"{name}: the ERROR lists no valid keywords: {msg}")
    return match.group(1).split(", ")


def same_sets(what, page_words, error_words):
    page, error = set(page_words), set(error_words)
    problems = []
    if len(page) != len(page_words):
        problems.append(f"the page lists some twice: {sorted(page_words)}")
    if page - error:
        problems.append(f"on the page but not accepted by the parser: {sorted(page - error)}")
    if error - page:
        problems.append(f"accepted by the parser but not on the page: {sorted(error - page)}")
    if problems:
        raise AssertionError(f"{what}: " + "; ".join(problems))
    return f"{what}: {len(page)}"


def test_pair_style_keywords():
    return same_sets("pair_style ssdem", group("pair_ssdem.md", "pair_style keywords"),
                     error_list("pair_style", pair_style="pair_style ssdem bogus 1"))


def test_pair_coeff_keywords():
    return same_sets("pair_coeff ssdem", group("pair_ssdem.md", "pair_coeff keywords"),
                     error_list("pair_coeff", extra="pair_coeff * * kn 1e4 bogus 1"))


def test_wall_types():
    return same_sets("fix wall/pkd types", group("fix_wall_pkd.md", "TYPE"),
                     error_list("wall_type", extra="fix w all wall/pkd bogus"))


def wall_page_keywords():
    page = "fix_wall_pkd.md"
    return [k for label in ("geometry keywords", "motion keywords", "material keywords",
                            "display keywords") for k in group(page, label)]


def test_wall_keywords():
    return same_sets("fix wall/pkd keywords", wall_page_keywords(),
                     error_list("wall_keyword", extra="fix w all wall/pkd plane bogus 1"))


def test_wall_file_keywords():
    """A wall file takes the same keywords as the command line."""
    return same_sets("wall file keywords", wall_page_keywords(),
                     error_list("wall_file", extra="fix w all wall/pkd file bad.walls",
                                files={"bad.walls": "wall type plane\nbogus 1\n"}))


def test_stl_keywords():
    """The page: 'the motion, material and display keywords, and' its own."""
    page = "fix_wall_pkd.md"
    words = (group(page, "stl keywords") + group(page, "motion keywords") +
             group(page, "material keywords") + group(page, "display keywords"))
    return same_sets("fix wall/pkd stl keywords", words,
                     error_list("stl_keyword", extra="fix w all wall/pkd stl mesh.stl bogus 1"))


def test_hsdem_keywords():
    return same_sets("fix hsdem", group("fix_hsdem.md", "keywords"),
                     error_list("hsdem", extra="fix h all hsdem bogus 1"))


def test_gravity_tree_keywords():
    return same_sets("fix gravity/tree", group("fix_gravity_tree.md", "keywords"),
                     error_list("gravity_tree", extra="fix g all gravity/tree bogus 1"))


# one sphere, no pair style: for fix hsdem and fix gravity/tree alone
BARE = pkdtest.SPHERES_HEAD + """region box block 0 1 0 1 0 1
create_box 1 box
create_atoms 1 single 0.5 0.5 0.5
set type 1 diameter 0.1 density 1000
{extra}
timestep 1e-5
run 0
"""


def test_unsupported_options_fail():
    """What the pages' restart/fix_modify/rRESPA sections call an ERROR is one, naming the
    option."""
    wall = "fix w all wall/pkd plane origin 0 0 0 orient 0 0 1"
    cases = [
        ("pair_mix", DECK.format(pair_style="pair_style ssdem",
                                 extra="pair_modify mix arithmetic"), ["mix", "arithmetic"]),
        ("pair_tail", DECK.format(pair_style="pair_style ssdem", extra="pair_modify tail yes"),
         ["tail"]),
        ("pair_respa", DECK.format(pair_style="pair_style ssdem", extra="run_style respa 2 2"),
         ["ssdem", "respa"]),
        ("wall_energy", DECK.format(pair_style="pair_style ssdem",
                                    extra=f"{wall}\nfix_modify w energy yes"), ["energy"]),
        ("wall_virial", DECK.format(pair_style="pair_style ssdem",
                                    extra=f"{wall}\nfix_modify w virial yes"), ["virial"]),
        ("hsdem_virial", BARE.format(extra="fix h all hsdem\nfix_modify h virial yes"),
         ["virial"]),
        ("hsdem_respa", BARE.format(extra="fix h all hsdem\nrun_style respa 2 2"),
         ["hsdem", "respa"]),
        ("gravity_virial", BARE.format(extra="fix g all gravity/tree\nfix_modify g virial yes"),
         ["virial"]),
        ("gravity_respa", BARE.format(extra="fix g all gravity/tree\nrun_style respa 2 2"),
         ["gravity/tree", "respa"]),
    ]
    n = pkdtest.malformed_decks_fail(cases, "docs/unsupported")
    # and what they call supported runs
    for name, deck in (
            ("pair_shift",
             DECK.format(pair_style="pair_style ssdem", extra="pair_modify shift yes")),
            ("gravity_energy_minimize",
             BARE.replace("run 0", "minimize 0 0 10 10").format(
                 # (softened: unsoftened, the minimizer may bring the two atoms onto one
                 # point, which is an ERROR; at what step depends on the CPU's rounding)
                 extra="create_atoms 1 single 0.5 0.5 0.8\n"
                       "fix g all gravity/tree G 1.0 softening plummer eps 0.05\n"
                       "fix_modify g energy yes"))):
        pkdtest.run(deck, f"docs/supported/{name}", timeout=60)
    return f"{n} ERRORs; pair_modify shift and fix_modify energy + minimize run"


def test_pages_ascii_and_sections():
    problems = []
    for page, style_section in PAGES.items():
        text = (DOCS / page).read_text(encoding="utf-8")
        for n, line in enumerate(text.splitlines(), 1):
            bad = sorted({c for c in line if ord(c) > 127})
            if bad:
                problems.append(f"{page}:{n}: not ASCII: {''.join(bad)}")
        headings = [line for line in text.splitlines() if line.startswith("## ")]
        for section in COMMON_SECTIONS + [style_section]:
            if section not in headings:
                problems.append(f"{page}: no section '{section}'")
    if problems:
        raise AssertionError("\n".join(problems))
    return f"{len(PAGES)} pages"


if __name__ == "__main__":
    pkdtest.main([test_pair_style_keywords, test_pair_coeff_keywords, test_wall_types,
                  test_wall_keywords, test_wall_file_keywords, test_stl_keywords,
                  test_hsdem_keywords, test_gravity_tree_keywords, test_unsupported_options_fail,
                  test_pages_ascii_and_sections])
