"""examples/hopper, run as its README says: the discharge follows Beverloo's law, with C and k
in the range examples/hopper/README.md justifies for a hopper this small (about 4 minutes)."""

import os
import re
import signal
import subprocess

import pkdtest

HOPPER = pkdtest.ROOT / "examples" / "hopper"


def hopper_follows_beverloo():
    # a folder of its own: test_liggghts_hopper's hopper and copies of the example use WORK/hopper
    work = pkdtest.WORK / "hopper_beverloo"
    # in a session of its own, so that a timeout also ends its mpirun and the ranks
    proc = subprocess.Popen([str(pkdtest.ROOT / ".venv" / "bin" / "python"),
                             str(HOPPER / "run_beverloo.py"), "--out", str(work)],
                            env=pkdtest.env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, start_new_session=True)
    # 4-10 minutes on 2 cores, over 15 on cores shared with other jobs: the limit is just
    # under ctest's 1800 s
    try:
        stdout, stderr = proc.communicate(timeout=1700)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        stdout, stderr = proc.communicate()
        raise AssertionError("run_beverloo.py did not finish in 1700 s:\n" + stdout[-3000:])
    assert proc.returncode == 0, stdout[-3000:] + stderr[-3000:]
    # the script's own verdict agrees with the checks below
    assert "\nverdict: as expected" in stdout, stdout[-3000:]
    summary = (work / "beverloo.md").read_text()
    m = re.search(r"C = (\S+) \+- (\S+), k = (\S+) \+- (\S+); rms residual (\S+)%, largest (\S+)%",
                  summary)
    assert m, summary
    c, k, largest = float(m.group(1)), float(m.group(3)), float(m.group(6))
    rates = [float(row.split("|")[3]) for row in summary.splitlines()[2:] if row.startswith("| ")]
    # the flow rate grows with the hole, and Beverloo's (D - k d)^(5/2) describes it: the
    # measured rates scatter by 1-2% between seeds, so 5% from the fit is a real misfit
    assert rates == sorted(rates) and len(rates) >= 4, rates
    assert largest < 5.0, summary
    # the README's range for this hopper (grain density): beds of earlier builds gave C = 0.30-0.33
    # and k = 1.16-1.36; S12's own flow rates, fitted so at D/d = 30-50, give 0.435 and 2.58
    assert 0.25 < c < 0.75, c
    assert 0.9 < k < 2.6, k
    # one hole: its W and no fit (a fit of one point has no line), re-read from the same runs
    one = subprocess.run([str(pkdtest.ROOT / ".venv" / "bin" / "python"), str(HOPPER / "run_beverloo.py"),
                          "--out", str(work), "--no-run", "--ratios", "6.25"],
                         env=pkdtest.env(), capture_output=True, text=True, timeout=120)
    assert one.returncode == 0, one.stdout[-2000:] + one.stderr[-2000:]
    w_one = float(re.search(r"One hole: W = (\S+) \+-", one.stdout).group(1))
    assert abs(w_one - rates[3]) < 1e-9 * rates[3], (w_one, rates)
    assert "\nverdict: " in one.stdout, one.stdout[-2000:]
    return f"C = {c}, k = {k}, largest residual {largest}%; one hole: W = {w_one} kg/s"


if __name__ == "__main__":
    pkdtest.main([hopper_follows_beverloo])
