"""``python -m benchmarks cold [--quick]``: what the first run after installing costs.

Each measurement runs in a fresh Python process (``sys.executable``, working directory the
repository root, so it is this checkout's code) with ``NUMBA_CACHE_DIR`` set to a new, empty
temporary directory, the state of a machine where meshkit has never run:

- every CLI verb of ``meshkit_cli.main.COMMANDS`` that runs kernels, on the bundled data/
  meshes (the command lines of README.md's command-line block; outputs go to a temporary
  directory): wall seconds of the whole process, seconds numba spent compiling, and the
  kernels that cost most;
- README.md's ``## Usage`` python block, run as one script;
- the warm first call: a second process on the cache the first one filled, timed from process
  start to the end of the first simplify / subdivide / remesh call (importing numba and meshkit,
  and reading the mesh, reported apart).

Compile seconds come from numba's event API (``numba.core.event``, ``"numba:compile"`` events,
one per dispatcher and signature compiled; cache loads raise none). A kernel's compile includes
the compiles of the kernels it calls, so each kernel is reported with its *self* time (its own
event minus the events nested in it) and its inclusive time; the process's compile total is the
sum of the outermost events, in the measured process only: what the second process of
meshkit/_ahead.py compiles meanwhile (simplify, remesh and compare on a first run) is not in
it, only in the wall time. ``view`` runs off-screen (``--screenshot``); ``demo`` and ``batch``
are not run: they are compositions of the verbs measured here (``batch`` compiles the simplify
kernels in every worker process).
"""

import json
import os
import subprocess
import sys
import tempfile
import time

from ._harness import ROOT

#: (verb, meshkit arguments with {out} for the output directory, target wall seconds)
VERBS = [
    ("info", ["info", "data/sphere_uv.obj"], 15),
    ("convert", ["convert", "data/sphere_uv.obj", "{out}/sphere.ply"], 15),
    ("subdivide", ["subdivide", "data/sphere_uv.obj", "{out}/sphere_loop.obj", "--scheme",
                   "loop", "--levels", "2", "--weights", "warren"], 15),
    ("simplify", ["simplify", "data/bumpy_torus.obj", "{out}/torus_low.obj", "--ratio", "0.1"],
     20),
    ("remesh", ["remesh", "data/cube_creases.obj", "{out}/cube_iso.obj", "--feature-angle", "40",
                "--edge-length", "0.1"], 15),
    ("compare", ["compare", "data/bumpy_torus.obj", "--operation", "simplify", "--ratio", "0.1",
                 "--samples", "20000"], 15),
    ("uv", ["uv", "data/sphere_uv.obj", "--texture-size", "2048", "--camera",
            "eye=0,-4,1,target=0,0,0,up=0,0,1,fov=35,size=1280x720"], 15),
    ("tessellate", ["tessellate", "data/teapot.bpt", "{out}/teapot.obj", "--tolerance", "1e-3",
                    "--reverse"], 15),
    ("view", ["view", "data/cube_creases.obj", "--edges", "--screenshot", "{out}/cube.png"], 15),
]
QUICK_VERBS = ("info", "subdivide", "simplify")
#: verbs of COMMANDS not run, and why (printed under the table)
NOT_RUN = {"demo": "runs the verbs above in one process",
           "batch": "the simplify verb in every worker process"}

#: first library call of a warm process: (name, setup statement, timed call)
WARM = {
    "simplify": ('m = mk.read("data/bumpy_torus.obj")', "mk.simplify(m, ratio=0.1)"),
    "subdivide": ('m = mk.read("data/cube_creases.obj")',
                  'mk.subdivide(m, "catmull-clark", levels=3)'),
    "remesh": ('m = mk.read("data/cube_creases.obj")',
               "mk.remesh(m, edge_length=0.1, feature_angle=40)"),
}
TARGET_README = 45.0
TARGET_WARM = 1.0


# --------------------------------------------------------------------------- compile events

class CompileRecorder:
    """Listener of numba's ``"numba:compile"`` events: per kernel (``module.qualname`` of the
    dispatcher's Python function) the number of signatures compiled, inclusive and self
    seconds. Use as a context manager (registers and unregisters itself).

    Events nest (compiling a kernel compiles the kernels it calls, in the same thread), so a
    stack of open events gives each one's self time: its duration minus its children's.
    """

    def __init__(self):
        from numba.core import event

        self._event = event

        class _Listener(event.Listener):
            def on_start(inner, ev):   # noqa: N805 - the recorder is the state
                self._stack.append([time.perf_counter(), 0.0])

            def on_end(inner, ev):     # noqa: N805
                self._close(ev.data["dispatcher"])

        self._listener = _Listener()
        self._stack = []
        self.kernels = {}            # name -> {"count", "inclusive", "self"}
        self.total = 0.0             # seconds of the outermost events

    def _close(self, dispatcher):
        if not self._stack:
            return
        t0, children = self._stack.pop()
        d = time.perf_counter() - t0
        if self._stack:
            self._stack[-1][1] += d
        else:
            self.total += d
        fn = getattr(dispatcher, "py_func", None)
        name = (f"{fn.__module__}.{fn.__qualname__}" if fn is not None
                else type(dispatcher).__name__)
        k = self.kernels.setdefault(name, {"count": 0, "inclusive": 0.0, "self": 0.0})
        k["count"] += 1
        k["inclusive"] += d
        k["self"] += d - children

    def __enter__(self):
        self._event.register("numba:compile", self._listener)
        return self

    def __exit__(self, *exc):
        self._event.unregister("numba:compile", self._listener)
        return False

    def top(self, n=5, key="self"):
        """The n kernels of most ``key`` seconds: [(name, stats)]."""
        return sorted(self.kernels.items(), key=lambda kv: -kv[1][key])[:n]

    def as_dict(self):
        return {"total": self.total, "kernels": self.kernels}


# --------------------------------------------------------------------------- README block

def usage_block(text):
    """The code of the first ```python block under README.md's ``## Usage`` heading (the
    blocks found by tests/test_docs.py's extractor, the one the docs tests run)."""
    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    from tests.test_docs import extract_blocks

    lines = text.splitlines()
    head = next((i + 1 for i, line in enumerate(lines) if line.strip() == "## Usage"), None)
    if head is None:
        raise LookupError("README.md has no '## Usage' heading")
    end = next((i + 1 for i in range(head, len(lines)) if lines[i].startswith("## ")),
               len(lines) + 1)
    for lang, line, code in extract_blocks(text):
        if lang == "python" and head < line < end:
            return code
    raise LookupError("README.md has no ```python block under '## Usage'")


# --------------------------------------------------------------------------- child process

def use_this_checkout():
    """Make ``meshkit`` and ``meshkit_cli`` import from this checkout (ROOT/meshkit, ROOT/cli).

    An editable install maps them with an import hook that Python consults only after
    ``sys.path``, so a non-editable copy of meshkit in another site-packages on the path (such
    as the system one under a venv made with system site packages) would win; ``meshkit_cli``
    has no folder of that name here to put first on the path, so it is loaded from cli/."""
    import importlib.util

    if sys.path[:1] != [str(ROOT)]:
        sys.path.insert(0, str(ROOT))
    cli = sys.modules.get("meshkit_cli")
    if cli is None or os.path.dirname(cli.__file__) != str(ROOT / "cli"):
        spec = importlib.util.spec_from_file_location(
            "meshkit_cli", ROOT / "cli" / "__init__.py",
            submodule_search_locations=[str(ROOT / "cli")])
        module = importlib.util.module_from_spec(spec)
        sys.modules["meshkit_cli"] = module
        spec.loader.exec_module(module)


def _code_paths():
    """Where the meshkit packages imported so far come from."""
    return {name: sys.modules[name].__file__ for name in ("meshkit", "meshkit_cli")
            if name in sys.modules}


def _child(argv):
    """``python -m benchmarks.bench_cold RESULT.json (cli ARGS... | script FILE |
    warm NAME)``: run one job with compile events recorded; write the results as JSON."""
    use_this_checkout()
    t_start = time.perf_counter()
    result_path, mode, rest = argv[0], argv[1], argv[2:]
    out = {}
    with CompileRecorder() as rec:
        if mode == "cli":
            import contextlib
            import io

            from meshkit_cli.main import main

            buf = io.StringIO()
            with contextlib.redirect_stdout(buf):
                try:
                    rc = main(rest)
                except SystemExit as exc:
                    rc = exc.code
            out["rc"] = rc
        elif mode == "script":
            import contextlib
            import io

            with open(rest[0]) as fh:
                code = fh.read()
            with contextlib.redirect_stdout(io.StringIO()):
                exec(compile(code, rest[0], "exec"), {"__name__": "__cold__"})
            out["rc"] = 0
        elif mode == "warm":
            setup, call = WARM[rest[0]]
            import meshkit as mk

            t_import = time.perf_counter()
            ns = {"mk": mk}
            exec(setup, ns)
            t_read = time.perf_counter()
            exec(call, ns)
            t_call = time.perf_counter()
            out.update(import_s=t_import - t_start, read_s=t_read - t_import,
                       call_s=t_call - t_read, end_epoch=time.time())
        else:
            raise SystemExit(f"unknown mode {mode!r}")
    out["in_process_s"] = time.perf_counter() - t_start
    out["code"] = _code_paths()
    out["compile"] = rec.as_dict()
    with open(result_path, "w") as fh:
        json.dump(out, fh)


def _run_child(args, cache_dir, tmp):
    """Run the child with ``args`` in a fresh interpreter on ``cache_dir``: (wall seconds,
    start epoch, child results, stderr tail)."""
    result = os.path.join(tmp, "result.json")
    if os.path.exists(result):
        os.remove(result)
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, PYVISTA_OFF_SCREEN="true")
    env.pop("MESHKIT_DEBUG", None)
    start = time.time()
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "benchmarks.bench_cold", result, *args],
                       cwd=ROOT, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    data = {}
    if os.path.exists(result):
        with open(result) as fh:
            data = json.load(fh)
    if r.returncode != 0 or data.get("rc", 0) not in (0, None):
        data.setdefault("error", (r.stderr.strip().splitlines() or ["?"])[-1])
    foreign = {k: v for k, v in data.get("code", {}).items()
               if not os.path.abspath(v).startswith(str(ROOT) + os.sep)}
    if foreign:
        data.setdefault("error", f"ran code from outside {ROOT}: {foreign}")
    return wall, start, data


# --------------------------------------------------------------------------- measurements

def _verdict(value, target):
    return "PASS" if value <= target else "MISS"


def _short(name):
    return name.replace("meshkit._kernels.", "").replace("<locals>.", "")


def measure(quick=False, out=sys.stdout):
    """Run the cold and warm measurements, print them, return the rows as dicts."""
    rows = []
    verbs = [v for v in VERBS if not quick or v[0] in QUICK_VERBS]
    print("cold start: a fresh process per line, empty NUMBA_CACHE_DIR "
          f"(load average {os.getloadavg()[0]:.2f} at start; compile s: in that process, not "
          "in the second one compiling ahead)", file=out)
    print(f"{'case':12} {'wall s':>7} {'compile s':>9} {'target':>8}  verdict  command", file=out)
    print("-" * 100, file=out)
    for name, args, target in verbs:
        with tempfile.TemporaryDirectory(prefix="meshkit-cold-") as tmp:
            cache = os.path.join(tmp, "numba_cache")
            os.mkdir(cache)
            argv = [a.format(out=tmp) for a in args]
            wall, _, data = _run_child(["cli", *argv], cache, tmp)
        rows.append(_print_row(name, wall, data, target,
                               "meshkit " + " ".join(args).replace("{out}", "TMP"), out))
    if not quick:
        with tempfile.TemporaryDirectory(prefix="meshkit-cold-") as tmp:
            cache = os.path.join(tmp, "numba_cache")
            os.mkdir(cache)
            script = os.path.join(tmp, "usage.py")
            with open(ROOT / "README.md") as fh:
                code = usage_block(fh.read())
            with open(script, "w") as fh:
                fh.write(code)
            wall, _, data = _run_child(["script", script], cache, tmp)
        rows.append(_print_row("README usage", wall, data, TARGET_README,
                               "README.md '## Usage' python block", out))
    print(file=out)
    print("warm first call: second process on the cache the first filled (seconds; 'to end' is "
          "process start to the end of the call)", file=out)
    print(f"{'call':10} {'cold call':>9} {'to end':>7} {'import':>7} {'read':>6} {'call':>6} "
          f"{'compiles':>8} {'target':>7}  verdict  code", file=out)
    print("-" * 100, file=out)
    for name in (("simplify",) if quick else WARM):
        with tempfile.TemporaryDirectory(prefix="meshkit-warm-") as tmp:
            cache = os.path.join(tmp, "numba_cache")
            os.mkdir(cache)
            _, _, cold = _run_child(["warm", name], cache, tmp)
            wall, start, data = _run_child(["warm", name], cache, tmp)
        if "call_s" not in data:
            print(f"{name:10} failed: {data.get('error') or cold.get('error')}", file=out)
            rows.append({"case": f"warm {name}", "error": data.get("error")})
            continue
        n_comp = sum(k["count"] for k in data["compile"]["kernels"].values())
        to_end = data["end_epoch"] - start
        print(f"{name:10} {cold.get('call_s', float('nan')):9.2f} {to_end:7.2f} "
              f"{data['import_s']:7.2f} {data['read_s']:6.2f} {data['call_s']:6.2f} "
              f"{n_comp:8d} {'<= 1':>7}  {_verdict(data['call_s'], TARGET_WARM):7}  "
              f"{WARM[name][1]}", file=out)
        rows.append({"case": f"warm {name}", "call_s": data["call_s"], "to_end_s": to_end,
                     "import_s": data["import_s"], "read_s": data["read_s"],
                     "cold_call_s": cold.get("call_s"), "compiles": n_comp,
                     "target": TARGET_WARM})
    print(file=out)
    print("not run: " + "; ".join(f"{k} ({v})" for k, v in NOT_RUN.items()), file=out)
    print(f"load average {os.getloadavg()[0]:.2f} at the end", file=out)
    return rows


def _print_row(name, wall, data, target, command, out):
    comp = data.get("compile", {})
    total = comp.get("total", float("nan"))
    err = f"  FAILED: {data['error']}" if "error" in data else ""
    print(f"{name:12} {wall:7.1f} {total:9.1f} {'<= ' + str(int(target)):>8}  "
          f"{_verdict(wall, target):7}  {command}{err}", file=out)
    kernels = comp.get("kernels", {})
    top = sorted(kernels.items(), key=lambda kv: -kv[1]["self"])[:6]
    if top:
        print(" " * 13 + "self/incl s: " + ", ".join(
            f"{_short(k)} {v['self']:.1f}/{v['inclusive']:.1f}"
            + (f" x{v['count']}" if v["count"] > 1 else "") for k, v in top), file=out)
    return {"case": name, "wall_s": wall, "compile_s": total, "target": target,
            "kernels": kernels, "error": data.get("error")}


def main(quick=False, json_path=None):
    rows = measure(quick)
    if json_path:
        with open(json_path, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    _child(sys.argv[1:])
