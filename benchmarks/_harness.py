"""Timing, peak memory and table printing for the benchmarks."""

import contextlib
import gc
import os
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("MESHKIT_SHARED", ROOT.parent / "shared"))
DATA = SHARED / "data"


def _flush_c_stdio():
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError):
        pass


@contextlib.contextmanager
def quiet_stdout():
    """Silence output written straight to file descriptor 1 (C++ libraries)."""
    sys.stdout.flush()
    saved = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            _flush_c_stdio()   # what the library left in C's stdout buffer goes to null too
            os.dup2(saved, 1)
            os.close(saved)


def _status(key):
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(key):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float("nan")


def reset_peak_memory():
    """Reset Linux's VmHWM (peak resident set) to the current resident set; returns the
    current resident set in MB, or NaN where /proc/self/clear_refs cannot be written."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        return float("nan")
    return _status("VmRSS")


def peak_since_reset_mb(before):
    """Peak resident memory (MB) since :func:`reset_peak_memory` returned ``before``."""
    return _status("VmHWM") - before


def peak_memory_mb(fn):
    """Peak resident memory (MB) above the level before the call, via Linux's VmHWM reset."""
    gc.collect()
    before = reset_peak_memory()
    if before != before:
        return before
    result = fn()
    peak = peak_since_reset_mb(before)
    del result
    return peak


def probe_memory(module, function, args):
    import json
    import subprocess

    r = subprocess.run([sys.executable, "-m", "benchmarks._memprobe", module, function,
                        json.dumps(list(args))], capture_output=True, text=True, cwd=ROOT)
    try:
        return float(r.stdout.strip().splitlines()[-1])
    except (ValueError, IndexError):
        return float("nan")


def time_and_peak(fn, repeat=5, warmup=1, setup=None):
    """(median wall time of ``fn()``, peak memory MB of its first timed call).

    ``fn(setup())`` when a setup is given; the setup is neither timed nor counted in memory.
    The peak is the resident set's high-water mark (Linux VmHWM, reset just before the call)
    above the resident set before it, measured in this process: memory the allocator kept from
    earlier calls (the warm-up, other implementations) is reused without raising the resident
    set, so it is a lower bound on what the call needs from a fresh process. Reading it happens
    outside the timed span.
    """
    peak = float("nan")

    def once(measure=False):
        nonlocal peak
        arg = setup() if setup is not None else None
        gc.collect()
        before = reset_peak_memory() if measure else float("nan")
        t0 = time.perf_counter()
        fn(arg) if setup is not None else fn()
        dt = time.perf_counter() - t0
        if measure and before == before:
            peak = peak_since_reset_mb(before)
        return dt

    for _ in range(warmup):
        once()
    times = [once(measure=(i == 0)) for i in range(repeat)]
    return statistics.median(times), peak


def median_time(fn, repeat=5, warmup=1, setup=None):
    """Median wall time of ``fn()`` (or ``fn(setup())`` with the setup not timed)."""
    return time_and_peak(fn, repeat=repeat, warmup=warmup, setup=setup)[0]


@dataclass
class Row:
    case: str
    impl: str
    seconds: float
    memory_mb: float = float("nan")
    note: str = ""
    #: how memory_mb was measured: "fresh" (a fresh process, benchmarks._memprobe) or
    #: "in-process" (the first timed call, see time_and_peak)
    memory_kind: str = "in-process"


@dataclass
class Group:
    """One case measured for meshkit and the anchors; a target is (anchor, max_ratio)."""

    case: str
    rows: list = field(default_factory=list)
    targets: list = field(default_factory=list)

    def add(self, impl, fn, repeat=5, memory=None, note="", setup=None):
        """Time ``fn`` (called as ``fn(setup())`` when a setup is given, setup untimed) and
        record its peak memory: in a fresh process when ``memory`` = (module, function, args)
        names a probe for :mod:`benchmarks._memprobe`, else in-process on the first timed call
        (:func:`time_and_peak`)."""
        t, mem = time_and_peak(fn, repeat=repeat, setup=setup)
        kind = "in-process"
        if memory:
            fresh = probe_memory(*memory)
            if fresh == fresh:
                mem, kind = fresh, "fresh"
        self.rows.append(Row(self.case, impl, t, mem, note, kind))
        return t

    def add_measured(self, impl, seconds, note=""):
        """Record a time measured elsewhere (an external program's own timing line)."""
        self.rows.append(Row(self.case, impl, seconds, note=note))

    def time_of(self, impl):
        for r in self.rows:
            if r.impl == impl:
                return r.seconds
        return None


def print_groups(groups, out=sys.stdout):
    w = max([len(g.case) for g in groups] + [10])
    print("peak MB: resident memory above the level before the call (Linux VmHWM reset); "
          "f = in a fresh process,\n  else in this process on the first timed call (memory "
          "the allocator kept from earlier runs is reused, so it can read lower)", file=out)
    print(f"{'case':{w}}  {'implementation':28} {'median s':>10} {'peak MB':>10} "
          f"{'meshkit/this':>12}", file=out)
    print("-" * (w + 67), file=out)
    verdicts = []
    for g in groups:
        mk_t = g.time_of("meshkit")
        for r in g.rows:
            ratio = "" if r.impl == "meshkit" or mk_t is None else f"{mk_t / r.seconds:12.3f}"
            mem = "" if r.memory_mb != r.memory_mb else (
                f"{r.memory_mb:8.1f} " + ("f" if r.memory_kind == "fresh" else " "))
            note = f"  {r.note}" if r.note else ""
            print(f"{g.case:{w}}  {r.impl:28} {r.seconds:10.4f} {mem:>10} {ratio:>12}{note}",
                  file=out)
        for anchor, limit in g.targets:
            other = g.time_of(anchor)
            if mk_t is None or other is None:
                continue
            ratio = mk_t / other
            verdicts.append(f"{g.case}: meshkit/{anchor} = {ratio:.3f} (target <= {limit}) "
                            f"{'PASS' if ratio <= limit else 'MISS'}")
        print(file=out)
    if verdicts:
        print("targets:", file=out)
        for v in verdicts:
            print("  " + v, file=out)
