"""examples/hopper, run as its README says: the discharge follows Beverloo's law, with C and k
in the range examples/hopper/README.md justifies for a hopper this small (about 4 minutes)."""

import re
import subprocess

import pkdtest

HOPPER = pkdtest.ROOT / "examples" / "hopper"


def hopper_follows_beverloo():
    work = pkdtest.WORK / "hopper"
    proc = subprocess.run([str(pkdtest.ROOT / ".venv" / "bin" / "python"),
                           str(HOPPER / "run_beverloo.py"), "--workdir", str(work)],
                          env=pkdtest.env(), capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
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
    # a hopper 14 d wide is narrower than Beverloo's validity (> D + 30 d): the README expects
    # C in about 0.3-0.7 (grain density) and k in about 1-2.5, against S12's 0.697 and 2.32
    assert 0.25 < c < 0.75, c
    assert 0.9 < k < 2.6, k
    return f"C = {c}, k = {k}, largest residual {largest}%"


if __name__ == "__main__":
    pkdtest.main([hopper_follows_beverloo])
