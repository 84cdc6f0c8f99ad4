"""pair_style ssdem: malformed input fails cleanly.

Each case is a small deck with one mistake. It must end with a non-zero return code, within a
timeout (no hang), not by a signal (no segfault or abort: a negative return code from
subprocess, or 128+signal from the shell/MPI launcher), and print a LAMMPS "ERROR" line that
names the offending keyword or value (an expected substring, case-insensitive).
Then the timestep check: h > tau/5 fails, tau/20 < h <= tau/5 warns, `check no` silences both.
"""

import math
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

# two equal spheres (diameter 1, density 1: m = pi/6), kn = 1e4, en = 1:
# tau = pi sqrt(mu / kn) with mu = m/2
MASS = math.pi / 6.0
TAU = math.pi * math.sqrt(MASS / 2.0 / 1.0e4)    # 0.0161

BASE = {
    "atom_style": "atom_style sphere",
    "comm": "comm_modify vel yes",
    "atoms": ("create_atoms 1 single 0 0 0\ncreate_atoms 2 single 0.99 0 0\n"
              "set type * diameter 1.0\nset type * density 1.0"),
    "dt": "timestep 1e-4",
    "pair_style": "pair_style ssdem",
    "pair_coeff": "pair_coeff * * kn 1e4",
    "fix": "fix 1 all nve/sphere",
    "run": "run 10",
}

TEMPLATE = """\
units lj
{atom_style}
{comm}
boundary f f f
region box block -3 3 -3 3 -3 3
create_box 2 box
{atoms}
{dt}
{pair_style}
{pair_coeff}
{fix}
{run}
"""

GOOD_MAT = """\
# test materials
units cgs
glass kn 1e4 kt 2857 en 0.9 et 0.9 mus 0.5
"""

MATERIAL_FILES = {
    "good.mat": GOOD_MAT,
    "badkey.mat": "units cgs\nglass kn 1e4 flavour 3\n",
    "badnum.mat": "units cgs\nglass kn 1e4 en abc\n",
    "badrange.mat": "units cgs\nglass kn 1e4 en 1.5\n",
    "nounits.mat": "glass kn 1e4 en 0.5\n",
    "badunits.mat": "units furlongs\nglass kn 1e4\n",
    "oddtokens.mat": "units cgs\nglass kn 1e4 en\n",
    "twice.mat": "units cgs\nglass kn 1e4\nglass kn 2e4\n",
    "nokn.mat": "# UNITS: lj\nglass en 0.5\n",
    # LAMMPS potential-file headers: units from the first line's UNITS: tag
    "lj.mat": "# DATE: 2026-12-20 UNITS: lj CONTRIBUTOR: tests\nglass kn 1e4 en 0.9\n",
    "si_header.mat": "# DATE: 2026-12-20 UNITS: si CONTRIBUTOR: tests\nglass kn 1e4\n",
    "contradict.mat": "# UNITS: lj\nunits cgs\nglass kn 1e4\n",
    # two walls, for the overlap messages' wall names
    "walls.txt": "wall\ntype plane\norigin 0 0 -3\norient 0 0 1\n"
                 "wall\ntype disk\norigin 0 0 0\norient 0 0 1\nradius 2\n",
}


def deck(**changes):
    parts = dict(BASE)
    parts.update(changes)
    return TEMPLATE.format(**parts)


def coeff(text):
    return {"pair_coeff": text}


def style(text):
    return {"pair_style": text}


# (name, deck changes, substring the ERROR line must contain)
CASES = [
    # pair_style keywords
    ("style_unknown_keyword", style("pair_style ssdem foo 1"), "foo"),
    ("style_missing_value", style("pair_style ssdem overlap/warn"), "overlap/warn"),
    ("style_non_numeric", style("pair_style ssdem overlap/warn abc"), "abc"),
    ("style_negative_warn", style("pair_style ssdem overlap/warn -0.1"), "overlap/warn"),
    ("style_error_above_1", style("pair_style ssdem overlap/error 2"), "overlap/error"),
    ("style_warn_above_error", style("pair_style ssdem overlap/warn 0.6 overlap/error 0.5"),
     "overlap/warn"),
    ("style_check_not_logical", style("pair_style ssdem check maybe"), "maybe"),
    # pair_coeff keywords and values
    ("coeff_no_kn", coeff("pair_coeff * * en 0.5"), "kn"),
    ("coeff_nothing", coeff("pair_coeff * *"), "pair_coeff"),
    ("coeff_kn_missing_value", coeff("pair_coeff * * kn"), "kn"),
    ("coeff_kn_negative", coeff("pair_coeff * * kn -5"), "kn"),
    ("coeff_kn_zero", coeff("pair_coeff * * kn 0"), "kn"),
    ("coeff_kn_non_numeric", coeff("pair_coeff * * kn abc"), "abc"),
    ("coeff_kt_negative", coeff("pair_coeff * * kn 1e4 kt -1"), "kt"),
    ("coeff_en_zero", coeff("pair_coeff * * kn 1e4 en 0"), "en"),
    ("coeff_en_above_1", coeff("pair_coeff * * kn 1e4 en 1.5"), "en"),
    ("coeff_et_negative", coeff("pair_coeff * * kn 1e4 et -0.2"), "et"),
    ("coeff_et_above_1", coeff("pair_coeff * * kn 1e4 et 1.0001"), "et"),
    ("coeff_mus_negative", coeff("pair_coeff * * kn 1e4 mus -1"), "mus"),
    ("coeff_mur_negative", coeff("pair_coeff * * kn 1e4 mur -0.1"), "mur"),
    ("coeff_mut_non_numeric", coeff("pair_coeff * * kn 1e4 mut xyz"), "xyz"),
    ("coeff_en_nan", coeff("pair_coeff * * kn 1e4 en nan"), "nan"),
    ("coeff_unknown_keyword", coeff("pair_coeff * * kn 1e4 bogus 3"), "bogus"),
    ("coeff_type_out_of_range", coeff("pair_coeff 1 3 kn 1e4"), "3"),
    ("coeff_type_non_numeric", coeff("pair_coeff a 1 kn 1e4"), "a"),
    # missing coefficients: type 2 never given (no 2 2 to mix from)
    # (LAMMPS's own Pair::init catches this first; its message lists the pairs on the lines
    # after the ERROR line, so the whole message is searched: see error_text)
    # (LAMMPS's own message: "2 2: is not set" in its status list in 22 Jul 2025, "All pair
    # coeffs are not set" in 29 Sep 2021)
    ("coeff_missing_pair", coeff("pair_coeff 1 1 kn 1e4"), "not set"),
    # material files
    ("material_missing_name", coeff("pair_coeff * * material good.mat"), "material"),
    # where it looked: the path given, then $LAMMPS_POTENTIALS (pkdtest sets it), and the remedy
    ("material_no_file", coeff("pair_coeff * * material nosuchfile.mat glass"),
     ["cannot open material file nosuchfile.mat", "from the working directory",
      "nosuchfile.mat in $LAMMPS_POTENTIALS (" + str(pkdtest.ROOT / "potentials") + ")",
      "set LAMMPS_POTENTIALS to its folder"]),
    ("material_no_file_in_folder", coeff("pair_coeff * * material some/dir/nosuch.mat glass"),
     ["looked for some/dir/nosuch.mat", "then for nosuch.mat in $LAMMPS_POTENTIALS"]),
    ("material_unreadable", coeff("pair_coeff * * material matdir glass"), "matdir"),
    ("material_unknown_name", coeff("pair_coeff * * material lj.mat basalt"),
     ["no material basalt in lj.mat", "it has: glass"]),
    ("material_bad_keyword", coeff("pair_coeff * * material badkey.mat glass"), "flavour"),
    ("material_bad_number", coeff("pair_coeff * * material badnum.mat glass"), "abc"),
    ("material_en_out_of_range", coeff("pair_coeff * * material badrange.mat glass"), "en"),
    ("material_no_units", coeff("pair_coeff * * material nounits.mat glass"), "units"),
    ("material_bad_units", coeff("pair_coeff * * material badunits.mat glass"), "units"),
    ("material_odd_tokens", coeff("pair_coeff * * material oddtokens.mat glass"),
     "oddtokens.mat:2"),
    ("material_defined_twice", coeff("pair_coeff * * material twice.mat glass"), "twice"),
    ("material_no_kn", coeff("pair_coeff * * material nokn.mat glass"),
     ["material glass in", "gives no kn", "add kn VALUE after it"]),
    ("coeff_no_kn_no_material", coeff("pair_coeff * * en 0.5"),
     ["kn is required", "give kn VALUE, or material FILE NAME"]),
    # lj units deck, cgs file: no conversion exists; the message names both and the remedy
    ("material_units_mismatch", {"pair_coeff": "pair_coeff * * material good.mat glass"},
     ["good.mat is in units cgs", "units lj are in use", "use a material file in units lj"]),
    ("material_header_units_mismatch", coeff("pair_coeff * * material si_header.mat glass"),
     ["si_header.mat is in units si but units lj are in use"]),
    ("material_shipped_file_in_lj", coeff("pair_coeff * * material pkddem.ssdem glass_beads"),
     ["pkddem.ssdem is in units si", "units lj are in use"]),
    ("material_header_contradicted", coeff("pair_coeff * * material contradict.mat glass"),
     ["contradict.mat:2", "'units cgs' contradicts the header's UNITS: lj"]),
    # the file's values are the start and later keywords override them: one written before
    # material would be lost, so it is an error that says to put material first
    ("coeff_keyword_before_material", coeff("pair_coeff * * kn 2e4 material lj.mat glass"),
     ["keyword kn comes before material", "put material FILE NAME first",
      "pair_coeff * * material lj.mat glass kn"]),
    ("coeff_material_twice",
     coeff("pair_coeff * * material lj.mat glass material lj.mat glass"),
     ["material given twice"]),
    # the atoms and the run
    ("wrong_atom_style", {"atom_style": "atom_style atomic",
                          "atoms": "create_atoms 1 single 0 0 0\ncreate_atoms 2 single 0.99 0 0"
                                   "\nmass * 1.0",
                          "fix": "fix 1 all nve"}, "sphere"),
    ("no_comm_vel", {"comm": ""}, "comm_modify vel yes"),
    ("timestep_above_tau_over_5", {"dt": f"timestep {TAU / 4:.6g}"}, "timestep"),
    ("overlap_beyond_error", {"atoms": "create_atoms 1 single 0 0 0\n"
                                       "create_atoms 2 single 0.6 0 0\n"
                                       "set type * diameter 1.0\nset type * density 1.0"},
     "overlap/error"),
    ("overlap_beyond_custom_error",
     {"pair_style": "pair_style ssdem overlap/warn 0.005 overlap/error 0.01"},
     "overlap/error"),
]


# the same on 2 ranks: an error raised on one rank only (error->one) must still end the job
MPI_CASES = [
    ("mpi_overlap_beyond_error", {"atoms": "create_atoms 1 single -0.3 0 0\n"
                                           "create_atoms 2 single 0.3 0 0\n"
                                           "set type * diameter 1.0\nset type * density 1.0"},
     "overlap/error"),
    ("mpi_coeff_en_above_1", coeff("pair_coeff * * kn 1e4 en 1.5"), "en"),
    ("mpi_no_comm_vel", {"comm": ""}, "comm_modify vel yes"),
]


def prepare_material_files(workdir):
    for name, text in MATERIAL_FILES.items():
        (workdir / name).write_text(text)
    (workdir / "matdir").mkdir(exist_ok=True)


def run_case(name, text, timeout=60, nprocs=1):
    workdir = pkdtest.WORK / "bad_input" / name
    workdir.mkdir(parents=True, exist_ok=True)
    prepare_material_files(workdir)
    try:
        return pkdtest.run(text, f"bad_input/{name}", nprocs=nprocs, timeout=timeout,
                           check=False), None
    except subprocess.TimeoutExpired:
        return None, f"hung (no exit within {timeout} s)"


def test_malformed_inputs_fail_with_message():
    assert len(CASES) >= 20
    problems = []
    for nprocs, name, changes, expected in ([(1,) + c for c in CASES] +
                                            [(2,) + c for c in MPI_CASES]):
        r, hang = run_case(name, deck(**changes), nprocs=nprocs)
        problem = pkdtest.malformed_input_problem(name, r, hang, expected)
        if problem:
            problems.append(problem)
    if problems:
        raise AssertionError(f"{len(problems)} of {len(CASES) + len(MPI_CASES)} cases:\n" +
                             "\n".join(problems))
    return (f"{len(CASES)} malformed decks on 1 rank and {len(MPI_CASES)} on 2 ranks each "
            f"failed with a message")


def ssdem_warnings(r):
    return [l for l in r.output.splitlines() if "WARNING" in l and "ssdem" in l]


def test_timestep_check():
    # tau/20 < h <= tau/5: runs, with one ssdem warning that names tau/20 and a safe value
    r, hang = run_case("ts_warn", deck(dt=f"timestep {TAU / 10:.6g}"))
    assert not hang, hang
    assert r.returncode == 0, f"h = tau/10 failed: {r.error_message()}"
    warns = [w for w in ssdem_warnings(r) if "tau/20" in w]
    assert warns, "h = tau/10 ran without the tau/20 warning"
    assert "tau/50" in warns[0], f"warning does not say what is safe: {warns[0]}"
    # h <= tau/20: no timestep warning
    r, hang = run_case("ts_ok", deck(dt=f"timestep {TAU / 50:.6g}"))
    assert not hang and r.returncode == 0, r.error_message() if r else hang
    assert not [w for w in ssdem_warnings(r) if "timestep" in w], ssdem_warnings(r)
    # check no: the warning and the error are both silenced
    for label, dt in (("ts_warn_check_no", TAU / 10), ("ts_error_check_no", TAU / 4)):
        r, hang = run_case(label, deck(dt=f"timestep {dt:.6g}",
                                       pair_style="pair_style ssdem check no"))
        assert not hang, hang
        assert r.returncode == 0, f"{label}: failed with check no: {r.error_message()}"
        assert not [w for w in ssdem_warnings(r) if "timestep" in w], \
            f"{label}: check no still warned: {ssdem_warnings(r)}"
    # the error says what would be safe (tau/50)
    r, hang = run_case("ts_error_msg", deck(dt=f"timestep {TAU / 4:.6g}"))
    assert not hang and r.returncode != 0
    assert "tau/50" in (r.error_message() or ""), r.error_message()
    return f"tau = {TAU:.4g}: error above tau/5, warning above tau/20, check no silences"


# Whole decks whose ERROR must name the command, the value and the remedy.
WALL_HEAD = """\
units si
atom_style sphere
boundary f f f
comm_modify vel yes
region box block -0.1 0.1 -0.1 0.1 -0.1 0.1
create_box 1 box
set_atoms_here
pair_style ssdem
pair_coeff * * kn 1e4
fix 1 all nve/sphere
"""

HSDEM_HEAD = """\
units lj
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
region box block -5 5 -5 5 -5 5
create_box 1 box
"""


def wall_deck(atom, walls):
    return (WALL_HEAD.replace("set_atoms_here", f"create_atoms 1 single {atom}\n"
                              "set atom 1 diameter 0.01 density 2500")
            + walls + "\ntimestep 1e-6\nrun 0\n")


def hsdem_deck(atom, walls, hsdem_args="walls w"):
    return (HSDEM_HEAD + f"create_atoms 1 single {atom}\n{walls}\nset group all diameter 1.0\n"
            f"set group all mass 1.0\nfix hs all hsdem {hsdem_args}\nrun 1\n")


MESSAGE_CASES = [
    # fix wall/pkd: an atom 0.6 R into a plane at the start (overlap/error 0.5)
    ("wall_overlap_plane", wall_deck("0 0 0.002", "fix floor all wall/pkd plane origin 0 0 0 "
                                     "orient 0 0 1"),
     ["Fix wall/pkd", "atom 1 overlaps wall 1 (plane) of fix wall/pkd floor", "by 0.6 of its "
      "radius (0.003) at step 0", "overlap/error 0.5", "create atoms clear of it",
      "reduce the timestep", "raise kn"]),
    ("wall_overlap_cylinder", wall_deck("0.048 0 0", "fix can all wall/pkd cylinder-finite "
                                        "origin 0 0 0 orient 0 0 1 radius 0.05 length 0.1"),
     ["wall 1 (cylinder-finite) of fix wall/pkd can", "0.6"]),
    ("wall_overlap_from_file", wall_deck("0 0 0.002", "fix box all wall/pkd file walls.txt"),
     ["wall 2 (disk of 2 in wall file walls.txt) of fix wall/pkd box"]),
    # fix hsdem: an atom 0.4 into a hard wall at the start, with overlap error (the default)
    ("hsdem_wall_overlap", hsdem_deck("0 0 0.1", "fix w all wall/pkd plane origin 0 0 0 "
                                      "orient 0 0 1"),
     ["Fix hsdem hs: atom 1 overlaps wall 1 (plane) of fix wall/pkd w by 0.4 at step 1",
      "create the atoms clear of the wall", "overlap repel, adjust or ignore"]),
    ("hsdem_wall_overlap_file", hsdem_deck("0 0 0.1", "fix w all wall/pkd file walls.txt"),
     ["overlaps wall 2 (disk of 2 in wall file walls.txt) of fix wall/pkd w"]),
    ("hsdem_atoms_overlap", hsdem_deck("0 0 0", "create_atoms 1 single 0.5 0 0", ""),
     ["Fix hsdem hs: atoms 1 and 2 overlap by 0.5 at step 1", "create the atoms apart",
      "overlap repel, adjust or ignore"]),
    ("hsdem_no_skin", hsdem_deck("0 0 0", "neighbor 0.0 bin", ""),
     ["Fix hsdem needs a neighbor skin > 0", "neighbor SKIN bin"]),
    ("wall_without_pair_style", wall_deck("0 0 0.02", "fix floor all wall/pkd plane origin 0 0 0 "
                                          "orient 0 0 1").replace("pair_style ssdem\n", "")
     .replace("pair_coeff * * kn 1e4\n", ""),
     ["Fix wall/pkd floor requires pair_style ssdem", "define pair_style ssdem",
      "fix hsdem's walls keyword"]),
]


def test_messages_name_command_value_and_remedy():
    problems = []
    for name, text, expected in MESSAGE_CASES:
        r, hang = run_case(name, text)
        problem = pkdtest.malformed_input_problem(name, r, hang, expected)
        if not problem and "hsdem: hsdem" in (r.error_text() or ""):
            problem = f"{name}: the message repeats its prefix: {r.error_text()}"
        if problem:
            problems.append(problem)
    if problems:
        raise AssertionError(f"{len(problems)} of {len(MESSAGE_CASES)} cases:\n" +
                             "\n".join(problems))
    return f"{len(MESSAGE_CASES)} decks each failed naming the command, value and remedy"


def test_restitution_ranges_are_one_rule_for_pairs_and_walls():
    """en and et: one rule per contact law, the same for pairs and walls (core/ssdem_material.h,
    restitution_problem). Soft-sphere (pair_coeff ssdem, fix wall/pkd under it): (0,1];
    hard-sphere (fix hsdem's en, et and its fix wall/pkd walls): en in [0,1], et in [-1,1].
    The edges run; values past them are ERRORs naming the command, keyword, value and range."""
    hard_wall = "fix w all wall/pkd plane origin 0 0 -2 orient 0 0 1 {}"
    accepted = [
        ("soft_pair_edges", deck(pair_coeff="pair_coeff * * kn 1e4 en 1e-6 et 1e-6")),
        ("soft_pair_one", deck(pair_coeff="pair_coeff * * kn 1e4 en 1 et 1")),
        ("soft_wall_edges", wall_deck("0 0 0.02", "fix floor all wall/pkd plane origin 0 0 0 "
                                      "orient 0 0 1 en 1e-6 epst 1")),
        ("hard_pair_edges", hsdem_deck("0 0 0", "velocity all set 0 0 -1", "en 0 et -1")),
        ("hard_wall_edges", hsdem_deck("0 0 0", hard_wall.format("epsn 0 epst -1") +
                                       "\nvelocity all set 0 0 -1")),
        ("hard_wall_one", hsdem_deck("0 0 0", hard_wall.format("en 1 et 1"))),
    ]
    problems = []
    for name, text in accepted:
        r, hang = run_case(name, text)
        if hang or r.returncode != 0:
            problems.append(f"{name}: refused: {hang or r.error_text()}")
    rejected = [
        ("soft_pair_en0", deck(pair_coeff="pair_coeff * * kn 1e4 en 0"),
         ["Pair_coeff ssdem", "en must lie in (0,1], not 0", "soft-sphere"]),
        ("soft_pair_et_negative", deck(pair_coeff="pair_coeff * * kn 1e4 et -1"),
         ["Pair_coeff ssdem", "et must lie in (0,1], not -1"]),
        # a soft wall with hard-sphere values: refused at the run, naming the wall
        ("soft_wall_en0", wall_deck("0 0 0.02", "fix floor all wall/pkd plane origin 0 0 0 "
                                    "orient 0 0 1 epsn 0"),
         ["Fix wall/pkd: en: en must lie in (0,1], not 0", "wall 1 (plane) of fix wall/pkd floor"]),
        ("soft_wall_et_negative", wall_deck("0 0 0.02", "fix floor all wall/pkd plane origin 0 0 0 "
                                            "orient 0 0 1 et -0.5"),
         ["Fix wall/pkd: et: et must lie in (0,1], not -0.5", "wall 1 (plane) of fix wall/pkd floor"]),
        ("hard_wall_et_below", hsdem_deck("0 0 0", hard_wall.format("epst -1.5")),
         ["Fix wall/pkd", "epst", "et must lie in [-1,1], not -1.5"]),
        ("hard_wall_en_negative", hsdem_deck("0 0 0", hard_wall.format("en -0.1")),
         ["Fix wall/pkd", "en must lie in [0,1], not -0.1"]),
        ("hard_pair_en_negative", hsdem_deck("0 0 0", "", "en -0.1"),
         ["Fix hsdem", "en must lie in [0,1], not -0.1", "hard-sphere"]),
        ("hard_pair_et_above", hsdem_deck("0 0 0", "", "et 1.5"),
         ["Fix hsdem", "et must lie in [-1,1], not 1.5"]),
    ]
    for name, text, expected in rejected:
        r, hang = run_case(name, text)
        problem = pkdtest.malformed_input_problem(name, r, hang, expected)
        if problem:
            problems.append(problem)
    if problems:
        raise AssertionError("\n".join(problems))
    return f"{len(accepted)} edge decks ran, {len(rejected)} decks past the edges refused"


def test_good_material_file_works():
    # control for the material cases: the same deck with a valid file (in cgs units) runs
    r, hang = run_case("material_good", deck(
        pair_coeff="pair_coeff * * material good.mat glass").replace("units lj", "units cgs"))
    assert not hang, hang
    assert r.returncode == 0, f"valid material file rejected: {r.error_message()}"
    # a file whose header's UNITS: match the run
    r, hang = run_case("material_header_good", deck(pair_coeff="pair_coeff * * material lj.mat glass"))
    assert not hang and r.returncode == 0, f"lj.mat rejected: {r.error_message() if r else hang}"
    # keywords after material override it: kn 1e9 makes tau 300 times shorter, so the deck's
    # timestep (tau/160 with the file's kn 1e4) now exceeds tau/5
    r, hang = run_case("material_override_applies",
                       deck(pair_coeff="pair_coeff * * material lj.mat glass kn 1e9"))
    assert not hang and r.returncode != 0, "kn 1e9 after material was not applied"
    assert "timestep" in (r.error_message() or ""), r.error_message()
    # the shipped si file in a cgs run: kn, kt converted, with a warning that says so
    r, hang = run_case("material_shipped_cgs", deck(
        pair_coeff="pair_coeff * * material pkddem.ssdem glass_beads kn 1e4 mus 0.3")
        .replace("units lj", "units cgs"))
    assert not hang and r.returncode == 0, f"cgs run rejected pkddem.ssdem: {r.error_message()}"
    warned = [l for l in r.output.splitlines() if "converting kn and kt" in l]
    assert warned and "from units si" in warned[0] and "to units cgs" in warned[0], warned
    return "valid material files accepted; keywords after material override it"


if __name__ == "__main__":
    pkdtest.main([test_malformed_inputs_fail_with_message, test_timestep_check,
                  test_messages_name_command_value_and_remedy,
                  test_restitution_ranges_are_one_rule_for_pairs_and_walls,
                  test_good_material_file_works])
