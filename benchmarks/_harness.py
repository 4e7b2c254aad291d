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


def peak_memory_mb(fn):
    """Peak resident memory (MB) above the level before the call, via Linux's VmHWM reset."""
    gc.collect()
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        return float("nan")
    before = _status("VmRSS")
    result = fn()
    peak = _status("VmHWM") - before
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


def median_time(fn, repeat=5, warmup=1, setup=None):
    """Median wall time of ``fn()`` (or ``fn(setup())`` with the setup not timed)."""
    def once():
        arg = setup() if setup is not None else None
        gc.collect()
        t0 = time.perf_counter()
        fn(arg) if setup is not None else fn()
        return time.perf_counter() - t0

    for _ in range(warmup):
        once()
    return statistics.median(once() for _ in range(repeat))


@dataclass
class Row:
    case: str
    impl: str
    seconds: float
    memory_mb: float = float("nan")
    note: str = ""


@dataclass
class Group:
    """One case measured for meshkit and the anchors; a target is (anchor, max_ratio)."""

    case: str
    rows: list = field(default_factory=list)
    targets: list = field(default_factory=list)

    def add(self, impl, fn, repeat=5, memory=None, note="", setup=None):
        """Time ``fn`` (called as ``fn(setup())`` when a setup is given, setup untimed);
        ``memory`` = (module, function, args) of a probe for :mod:`benchmarks._memprobe` to
        measure peak memory in a fresh process."""
        t = median_time(fn, repeat=repeat, setup=setup)
        mem = probe_memory(*memory) if memory else float("nan")
        self.rows.append(Row(self.case, impl, t, mem, note))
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
    print(f"{'case':{w}}  {'implementation':28} {'median s':>10} {'peak MB':>9} "
          f"{'meshkit/this':>12}", file=out)
    print("-" * (w + 66), file=out)
    verdicts = []
    for g in groups:
        mk_t = g.time_of("meshkit")
        for r in g.rows:
            ratio = "" if r.impl == "meshkit" or mk_t is None else f"{mk_t / r.seconds:12.3f}"
            mem = "" if r.memory_mb != r.memory_mb else f"{r.memory_mb:9.1f}"
            note = f"  {r.note}" if r.note else ""
            print(f"{g.case:{w}}  {r.impl:28} {r.seconds:10.4f} {mem:>9} {ratio:>12}{note}",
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
