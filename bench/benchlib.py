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
