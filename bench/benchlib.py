"""Helpers shared by the benchmark scripts in bench/ (import with bench/ on sys.path)."""


def cpu_name():
    """The CPU model from /proc/cpuinfo, for the results' headers."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def run_on_own_core(run, min_cpu, describe, tries=3):
    """Calls run() (a timed benchmark run whose result has "cpu", its CPU use in percent of its
    wall time) until one had its core to itself (cpu >= min_cpu), at most `tries` times, printing
    describe(result) for each; returns the last result."""
    for attempt in range(tries):
        t = run()
        busy = t["cpu"] < min_cpu
        again = ", shared core: again" if busy and attempt < tries - 1 else ""
        print(f"{describe(t)} ({t['cpu']:.0f}% CPU{again})", flush=True)
        if not busy:
            break
    return t
