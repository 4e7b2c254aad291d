"""Batch jobs over many mesh files: a local process pool, or a Dask cluster.

``mk.batch.run(inputs, operation, out_dir=..., options=...)`` runs one operation
(``"simplify"``, ``"remesh"``, ``"subdivide"`` or ``"info"``) on every input file, one task per
file, and writes the outputs under ``out_dir`` mirroring the input tree. A file that fails
(malformed, non-manifold without ``repair``, over its time limit, or killing its worker) is
recorded in the manifest and the others go on.

Execution
---------
- ``scheduler=None``: a pool of ``workers`` long-lived worker processes on this machine. Each
  loads meshkit (and numba's on-disk kernel cache) once; the numba / BLAS thread counts of a
  worker are set to ``cpu_count // workers`` so the pool does not oversubscribe the cores.
  A worker that exceeds ``timeout`` on a file, or dies, is killed and replaced.
- ``scheduler="local"``: a ``distributed.LocalCluster`` of ``workers`` processes with one thread
  each; ``scheduler="tcp://host:8786"``: an existing Dask cluster. One Dask task per file; the
  workers read the inputs and write the outputs themselves (paths they can see, or fsspec URLs
  such as ``s3://bucket/meshes/``), only the manifest records travel back, as they finish.

The manifest (JSON lines, one per finished file, appended and flushed as each file finishes)
is described in docs/batch.md; :data:`MANIFEST_FIELDS` lists its fields.
"""

import glob as _glob
import hashlib
import json
import os
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InvalidInputError, MeshkitError

__all__ = ["run", "BatchReport", "discover", "process_file", "check_scheduler", "OPERATIONS",
           "MANIFEST_FIELDS"]

OPERATIONS = ("simplify", "remesh", "subdivide", "info")

#: the fields of a manifest record, in order
MANIFEST_FIELDS = ("input", "output", "operation", "status", "error_type", "error",
                   "faces_in", "faces_out", "seconds", "hausdorff_max", "hausdorff_mean",
                   "job")

_MESH_EXTENSIONS = (".obj", ".off", ".ply", ".stl")
# options that the batch layer handles itself (the rest go to the operation's function)
_COMMON_OPTIONS = {"repair", "format", "binary"}
_EXTRA_OPTIONS = {"simplify": {"samples"}, "remesh": set(),
                  "subdivide": {"scheme", "levels", "triangulate"}, "info": set()}
_DEFAULT_SAMPLES = 100_000     # Hausdorff surface samples per side, as `meshkit simplify`
# thread pools of a worker: numba, OpenMP/BLAS (numpy, scipy), libigl (the Hausdorff estimate)
_THREAD_VARIABLES = ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS",
                     "MKL_NUM_THREADS", "IGL_NUM_THREADS")


# ---------------------------------------------------------------------------------------------
# report


@dataclass
class BatchReport:
    """What :func:`run` did: one manifest record (a dict, see :data:`MANIFEST_FIELDS`) per
    input file, in input order.

    Attributes
    ----------
    records : list of dict
    manifest : str or None
        Path of the JSON-lines manifest the records were appended to.
    seconds : float
        Wall time of the whole batch.
    """

    records: list = field(default_factory=list)
    manifest: str = None
    seconds: float = 0.0

    def count(self, status):
        return sum(1 for r in self.records if r["status"] == status)

    @property
    def n_ok(self):
        return self.count("ok")

    @property
    def n_failed(self):
        return self.count("error")

    @property
    def n_skipped(self):
        return self.count("skipped")

    @property
    def failed(self):
        """The records of the files that failed."""
        return [r for r in self.records if r["status"] == "error"]

    @property
    def all_ok(self):
        return self.n_failed == 0

    def __str__(self):
        return (f"{len(self.records)} files: {self.n_ok} ok, {self.n_skipped} skipped "
                f"(done before), {self.n_failed} failed in {self.seconds:.1f} s")


# ---------------------------------------------------------------------------------------------
# paths: local files and fsspec URLs


def _is_url(path):
    s = str(path)
    return "://" in s and not s.startswith("file://")


def _fs(url):
    from ._optional import require

    fsspec = require("fsspec", f"reading and writing URLs ({url})")
    return fsspec.core.url_to_fs(url)


def _has_magic(s):
    return any(c in s for c in "*?[")


def _join(base, rel):
    if _is_url(base):
        return base.rstrip("/") + "/" + rel.replace(os.sep, "/")
    return os.path.join(base, rel)


def _exists(path):
    if _is_url(path):
        fs, p = _fs(path)
        return fs.exists(p)
    return os.path.isfile(path)


def discover(inputs, exclude=None):
    """Expand files, folders (recursive, the extensions meshkit reads) and glob patterns.

    Parameters
    ----------
    inputs : str, Path or sequence of them
        Local paths or fsspec URLs (``s3://bucket/scans/``, ``gs://...``, ``memory://...``).
    exclude : str, optional
        A folder whose files are never inputs (the output folder, when it lies inside an input
        folder).

    Returns
    -------
    list of (str, str)
        ``(input, relative output path)``: files found in a folder or by a glob keep their path
        relative to that folder (or to the glob's fixed prefix), a file given by name keeps its
        name. Duplicates are dropped; a folder's files are sorted.

    Raises
    ------
    InvalidInputError
        A glob or folder that matches no mesh file, or inputs that all lie under
        ``exclude``.
    """
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    excl = None
    if exclude is not None and not _is_url(exclude):
        excl = os.path.abspath(exclude) + os.sep
    found, seen, excluded = [], set(), []

    def add(path, rel):
        key = path if _is_url(path) else os.path.abspath(path)
        if excl and key.startswith(excl):
            excluded.append(key)
            return
        if key in seen:
            return
        seen.add(key)
        found.append((key, rel))

    for item in inputs:
        s = os.fspath(item)
        if _is_url(s):
            fs, p = _fs(s)
            if _has_magic(p):
                base = p[:min(p.index(c) for c in "*?[" if c in p)].rsplit("/", 1)[0]
                matches = sorted(q for q in fs.glob(p) if fs.isfile(q))
            elif fs.isdir(p):
                base = p.rstrip("/")
                matches = sorted(q for q in fs.find(p)
                                 if q.lower().endswith(_MESH_EXTENSIONS))
            else:
                add(s, p.rsplit("/", 1)[-1])
                continue
            if not matches:
                raise InvalidInputError(f"{s}: no mesh files ({', '.join(_MESH_EXTENSIONS)})")
            for q in matches:
                add(fs.unstrip_protocol(q), q[len(base):].lstrip("/"))
        elif _has_magic(s):
            matches = sorted(q for q in _glob.glob(s, recursive=True) if os.path.isfile(q))
            if not matches:
                raise InvalidInputError(f"{s}: no file matches")
            prefix = s[:min(s.index(c) for c in "*?[" if c in s)]
            base = os.path.dirname(prefix) if not prefix.endswith(os.sep) else prefix
            for q in matches:
                add(q, os.path.relpath(q, base or "."))
        elif os.path.isdir(s):
            matches = []
            for root, dirs, files in os.walk(s):
                dirs.sort()
                matches.extend(os.path.join(root, f) for f in sorted(files)
                               if f.lower().endswith(_MESH_EXTENSIONS))
            if not matches:
                raise InvalidInputError(f"{s}: no mesh files ({', '.join(_MESH_EXTENSIONS)})")
            for q in matches:
                add(q, os.path.relpath(q, s))
        else:
            add(s, os.path.basename(s))   # a missing file is reported by its task
    if not found and excluded:
        raise InvalidInputError(f"every input file lies under the output folder {exclude} "
                                f"(files there are never inputs); give another output folder")
    return found


def _output_rel(rel, operation, fmt):
    stem, ext = os.path.splitext(rel)
    if operation == "info":
        return stem + ".json"
    return stem + ("." + fmt if fmt else ext.lower())


# ---------------------------------------------------------------------------------------------
# options


def _operation_function(operation):
    from .remesh import remesh
    from .simplify import simplify
    from .subdivision import subdivide

    return {"simplify": simplify, "remesh": remesh, "subdivide": subdivide,
            "info": None}[operation]


def _check_options(operation, options):
    import inspect

    if operation not in OPERATIONS:
        raise InvalidInputError(f"unknown operation {operation!r}; one of "
                                f"{', '.join(OPERATIONS)}")
    options = dict(options or {})
    fn = _operation_function(operation)
    accepted = set(_COMMON_OPTIONS) | _EXTRA_OPTIONS[operation]
    if fn is not None:
        sig = inspect.signature(fn)
        accepted |= {n for n, p in sig.parameters.items()
                     if p.kind == p.KEYWORD_ONLY
                     and n not in ("progress", "return_report", "return_operator")}
    unknown = sorted(set(options) - accepted)
    if unknown:
        raise InvalidInputError(f"{operation}: unknown option(s) {', '.join(unknown)}; "
                                f"accepted: {', '.join(sorted(accepted))}")
    fmt = options.get("format")
    if fmt is not None:
        fmt = str(fmt).lower().lstrip(".")
        if "." + fmt not in _MESH_EXTENSIONS:
            raise InvalidInputError(f"format {fmt!r}: one of obj, off, ply, stl")
        options["format"] = fmt
    _check_values(operation, options)
    return options


def _check_values(operation, options):
    """Run the operation's own validator (the one its single-file command and
    :func:`meshkit.crossval.compare` use) on the options it knows, so a bad value is refused
    before any file runs, with the same message."""
    if operation == "info":
        return
    if operation == "simplify":
        from .simplify import OPTIONS, check_options
        samples = options.get("samples")
        if samples is not None and not (isinstance(samples, (int, float))
                                        and not isinstance(samples, bool) and samples >= 0):
            raise InvalidInputError(f"samples must be >= 0, got {samples!r}")
    elif operation == "remesh":
        from .remesh import OPTIONS, check_options
    else:
        from .subdivision import OPTIONS, check_options
    check_options(**{k: v for k, v in options.items() if k in OPTIONS.options})


def _job_id(operation, options):
    text = json.dumps({"operation": operation, "options": options}, sort_keys=True,
                      default=str)
    return hashlib.sha1(text.encode()).hexdigest()[:12]


# ---------------------------------------------------------------------------------------------
# one file


def _info_report(mesh):
    from .report import info_report

    return info_report(mesh)


def _atomic_write_bytes(data, path):
    from .io import write_bytes

    write_bytes(data, path)


def _compute(task, local_in, local_out):
    """Read, run the operation, write; fills the record's numbers."""
    from . import io
    from .remesh import remesh
    from .simplify import simplify
    from .subdivision import subdivide

    op, opts = task["operation"], dict(task["options"])
    rec = {}
    repair = opts.pop("repair", False)
    fmt = opts.pop("format", None)
    write_opts = {"binary": opts.pop("binary")} if "binary" in opts else {}
    mesh = io.read(local_in, repair=repair)
    rec["faces_in"] = int(mesh.n_faces)
    if op == "info":
        rep = _info_report(mesh)
        rep["input"] = task["input"]
        from .report import dumps

        _atomic_write_bytes((dumps(rep) + "\n").encode(), local_out)
        rec["faces_out"] = None
        return rec
    if op == "simplify":
        samples = int(opts.pop("samples", _DEFAULT_SAMPLES))
        out, rep = simplify(mesh, return_report=True, **opts)
        from .crossval import simplification_error

        err = simplification_error(mesh, out, rep, samples)
        if err is not None:
            rec["hausdorff_max"], rec["hausdorff_mean"] = err
    elif op == "remesh":
        out = remesh(mesh, **opts)
    else:
        scheme = opts.pop("scheme", "catmull-clark")
        levels = int(opts.pop("levels", 1))
        if opts.pop("triangulate", False):
            mesh = mesh.triangulate()
        out = subdivide(mesh, scheme, levels, **opts)
    del mesh
    rec["faces_out"] = int(out.n_faces)
    io.write(out, local_out, format=fmt, **write_opts)
    return rec


def _remove_partial(output):
    """Delete the temporary files that a killed attempt at ``output`` left behind (mk.write's
    ``.NAME.*.tmp`` next to it; a SIGKILL leaves no chance to clean up)."""
    if _is_url(output):
        return
    d, base = os.path.split(os.path.abspath(output))
    for tmp in _glob.glob(os.path.join(_glob.escape(d), "." + _glob.escape(base) + ".*.tmp")):
        try:
            os.unlink(tmp)
        except OSError:
            pass


def _error_text(exc):
    msg = " ".join(str(exc).split())
    if isinstance(exc, OSError) and not isinstance(exc, MeshkitError) and exc.strerror:
        msg = f"{exc.filename or ''}: {exc.strerror}".strip(": ")
    return msg or type(exc).__name__


def process_file(task):
    """Run one batch task: read ``task["input"]``, run the operation, write ``task["output"]``
    atomically, and return the manifest record. Never raises for a bad file: the error goes
    into the record.

    Parameters
    ----------
    task : dict
        ``input``, ``output`` (local paths or fsspec URLs), ``operation``, ``options`` (checked
        by :func:`run`), ``job``.

    Returns
    -------
    dict
        The manifest record (:data:`MANIFEST_FIELDS`); ``status`` is ``"ok"`` or ``"error"``.
    """
    rec = _record(task, "error")
    t0 = time.perf_counter()
    tmpdir = None
    try:
        local_in, local_out = task["input"], task["output"]
        if not _is_url(local_in) and not os.path.exists(local_in):
            from .errors import MeshIOError

            raise MeshIOError(f"{local_in}: no such file or directory")
        if _is_url(local_in) or _is_url(local_out):
            tmpdir = tempfile.mkdtemp(prefix="meshkit-batch-")
        if _is_url(local_in):
            fs, p = _fs(local_in)
            local_in = os.path.join(tmpdir, "in" + os.path.splitext(p)[1])
            fs.get(p, local_in)
        if _is_url(local_out):
            local_out = os.path.join(tmpdir, "out" + os.path.splitext(task["output"])[1])
        else:
            os.makedirs(os.path.dirname(os.path.abspath(local_out)), exist_ok=True)
            _remove_partial(local_out)
        rec.update(_compute(task, local_in, local_out))
        if _is_url(task["output"]):
            fs, p = _fs(task["output"])
            fs.makedirs(p.rsplit("/", 1)[0], exist_ok=True)
            fs.put(local_out, p + ".part")      # readers never see a partial object
            fs.mv(p + ".part", p)
        rec["status"] = "ok"
    except MemoryError:
        rec["error_type"], rec["error"] = "MemoryError", "out of memory"
    except Exception as exc:  # noqa: BLE001 - one file's failure must not stop the batch
        rec["error_type"], rec["error"] = type(exc).__name__, _error_text(exc)
    finally:
        if tmpdir is not None:
            import shutil

            shutil.rmtree(tmpdir, ignore_errors=True)
    rec["seconds"] = round(time.perf_counter() - t0, 4)
    return rec


def _record(task, status, **kw):
    rec = dict.fromkeys(MANIFEST_FIELDS)
    rec.update(input=task["input"], output=task["output"], operation=task["operation"],
               status=status, job=task["job"])
    rec.update(kw)
    return rec


# ---------------------------------------------------------------------------------------------
# worker processes (used by the local pool, and by Dask tasks that have a time limit)


def _limit_threads(n):
    """In a worker: numba's thread pool to ``n`` threads."""
    try:
        import numba

        numba.set_num_threads(max(1, min(int(n), numba.config.NUMBA_NUM_THREADS)))
    except Exception:  # noqa: BLE001 - numba without a threading layer: nothing to limit
        pass


def _warm_up(operation, options):
    """Run the operation once on a small generated mesh, so numba's kernels are loaded (or,
    on the first run after installing, compiled) before a file's time limit starts."""
    from . import shapes

    opts = {k: v for k, v in options.items() if k not in _COMMON_OPTIONS}
    mesh = shapes.icosphere(2)
    try:
        if operation == "simplify":
            opts.pop("samples", None)
            opts.update(target_faces=mesh.n_faces // 2, ratio=None, max_error=None)
            _operation_function(operation)(mesh, **opts)
        elif operation == "remesh":
            opts["iterations"] = 1
            opts.pop("edge_length", None)
            _operation_function(operation)(mesh, **opts)
        elif operation == "subdivide":
            scheme = opts.pop("scheme", "catmull-clark")
            opts.pop("levels", None)
            opts.pop("triangulate", None)
            _operation_function(operation)(mesh, scheme, 1, **opts)
        else:
            _info_report(mesh)
    except Exception:  # noqa: BLE001 - the real files will report any problem
        pass


def _worker_main(fd, threads):
    """Entry point of a worker process, over one socket: the first message is the warm-up
    (operation, options); then tasks in, ("start",) and ("done", record) out."""
    from multiprocessing.connection import Connection

    conn = Connection(fd)
    _limit_threads(threads)
    from . import io, remesh, simplify, subdivision  # noqa: F401 - loaded once per worker

    warmed = set()
    while True:
        try:
            task = conn.recv()
        except EOFError:
            return
        if task is None:
            return
        key = task["job"]
        if key not in warmed:
            _warm_up(task["operation"], task["options"])
            warmed.add(key)
        conn.send(("start",))
        conn.send(("done", process_file(task)))


class _Worker:
    """One worker process (``python -c ...`` over a socket pair). Not multiprocessing: a Dask
    worker is a daemonic process, which multiprocessing does not let have children."""

    def __init__(self, threads):
        import socket
        import subprocess
        from multiprocessing.connection import Connection

        parent, child = socket.socketpair()
        env = dict(os.environ)
        for var in _THREAD_VARIABLES:
            env[var] = str(threads)
        # the workers already use the cores: no second process compiling ahead in each
        env["MESHKIT_COMPILE_AHEAD"] = "0"
        # the child imports meshkit from where this process did
        pkg_root = str(Path(__file__).resolve().parents[1])
        env["PYTHONPATH"] = os.pathsep.join([pkg_root] + [p for p in
                                            env.get("PYTHONPATH", "").split(os.pathsep) if p])
        self.stderr = tempfile.TemporaryFile()
        code = (f"from meshkit.batch import _worker_main; "
                f"_worker_main({child.fileno()}, {int(threads)})")
        self.proc = subprocess.Popen([sys.executable, "-c", code], pass_fds=(child.fileno(),),
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                                     stderr=self.stderr, env=env)
        child.close()
        self.conn = Connection(parent.detach())
        self.task = None
        self.deadline = None

    def submit(self, task, timeout):
        """Send a task; its clock starts at the worker's ("start",) (after the warm-up)."""
        self.task = task
        self.timeout = timeout
        self.started = time.perf_counter()
        self.deadline = None
        self.conn.send(task)

    def receive(self):
        """The record of the current task, or None if only its start came in (the deadline
        is set then). Raises EOFError / OSError when the worker died."""
        msg = self.conn.recv()
        if msg[0] == "start":
            self.started = time.perf_counter()
            if self.timeout is not None:
                self.deadline = self.started + self.timeout
            return None
        return msg[1]

    def kill(self):
        try:
            self.proc.kill()
        except OSError:
            pass
        self.proc.wait()
        self.close()

    def close(self):
        try:
            self.conn.close()
        except OSError:
            pass
        self.stderr.close()

    def stop(self):
        try:
            self.conn.send(None)
            self.proc.wait(timeout=10)
        except Exception:  # noqa: BLE001 - already gone, or stuck: kill it
            self.kill()
            return
        self.close()

    def death_message(self):
        code = self.proc.wait()
        self.stderr.seek(0)
        lines = [ln for ln in self.stderr.read().decode(errors="replace").splitlines()
                 if ln.strip()]
        why = f"; last message: {lines[-1].strip()}" if lines else ""
        return f"worker process died (exit code {code}){why}"


def _timeout_record(task, timeout, seconds):
    return _record(task, "error", error_type="Timeout",
                   error=f"took longer than the time limit of {timeout:g} s; worker killed",
                   seconds=round(seconds, 4))


def _worker_threads(workers):
    return max(1, (os.cpu_count() or 1) // max(1, workers))


def _run_pool(tasks, workers, timeout, emit):
    """The local process pool: at most ``workers`` processes, one task each at a time; a task
    past its deadline or whose worker died gets an error record and a fresh worker."""
    from multiprocessing.connection import wait

    threads = _worker_threads(workers)
    pending = list(reversed(tasks))
    idle, busy = [], {}
    try:
        while pending or busy:
            while pending and len(busy) < workers:
                w = idle.pop() if idle else _Worker(threads)
                w.submit(pending.pop(), timeout)
                busy[w.conn] = w
            deadlines = [w.deadline for w in busy.values() if w.deadline is not None]
            wait_for = (None if not deadlines
                        else max(0.0, min(deadlines) - time.perf_counter()))
            ready = wait(list(busy), timeout=wait_for)
            for conn in ready:
                w = busy[conn]
                try:
                    rec = w.receive()
                    if rec is None:
                        continue
                    del busy[conn]
                except (EOFError, OSError):
                    del busy[conn]
                    rec = _record(w.task, "error", error_type="WorkerDied",
                                  error=w.death_message(),
                                  seconds=round(time.perf_counter() - w.started, 4))
                    w.close()
                    _remove_partial(w.task["output"])
                    emit(rec)
                    continue
                idle.append(w)
                emit(rec)
            now = time.perf_counter()
            for conn, w in list(busy.items()):
                if w.deadline is not None and now >= w.deadline and conn not in ready:
                    del busy[conn]
                    w.kill()
                    _remove_partial(w.task["output"])
                    emit(_timeout_record(w.task, timeout, now - w.started))
    finally:
        for w in busy.values():
            w.kill()
        for w in idle:
            w.stop()


def _run_serial(tasks, emit):
    for task in tasks:
        emit(process_file(task))


# ---------------------------------------------------------------------------------------------
# Dask


_LOCAL = threading.local()


def _dask_task(task, timeout, threads):
    """A Dask task: process one file in the Dask worker; with a time limit, in a child process
    of it that is killed (and replaced on the next task) when the file overruns."""
    if timeout is None:
        from . import _ahead

        _limit_threads(threads)
        with _ahead.off():      # the cluster's workers use the cores
            return process_file(task)
    w = getattr(_LOCAL, "worker", None)
    if w is None or w.proc.poll() is not None:
        w = _LOCAL.worker = _Worker(threads)
    w.submit(task, timeout)
    try:
        while True:
            if w.deadline is not None and not w.conn.poll(
                    max(0.0, w.deadline - time.perf_counter())):
                _LOCAL.worker = None
                w.kill()
                _remove_partial(task["output"])
                return _timeout_record(task, timeout, time.perf_counter() - w.started)
            rec = w.receive()
            if rec is not None:
                return rec
    except (EOFError, OSError):
        _LOCAL.worker = None
        rec = _record(task, "error", error_type="WorkerDied", error=w.death_message(),
                      seconds=round(time.perf_counter() - w.started, 4))
        w.close()
        _remove_partial(task["output"])
        return rec


def _dask():
    from ._optional import require

    # distributed imports dask: a missing dask fails here too, with the same hint
    return require("distributed", "the Dask scheduler (meshkit.batch)")


def check_scheduler(scheduler):
    """Raise InvalidInputError unless ``scheduler`` is None, ``"local"`` or a Dask address
    ``tcp://host:port`` (also ``tls://``, ``ucx://``, ``inproc://``)."""
    import re

    if scheduler is None or scheduler == "local":
        return
    if not (isinstance(scheduler, str)
            and re.fullmatch(r"(tcp|tls|ucx)://[^\s:/]+:\d+/?|inproc://\S+", scheduler)):
        raise InvalidInputError(f"scheduler {scheduler!r}: must be 'local' or a Dask "
                                f"scheduler address tcp://host:port")


def _run_dask(tasks, scheduler, workers, timeout, emit):
    distributed = _dask()
    cluster = None
    if scheduler == "local":
        threads = _worker_threads(workers)
        cluster = distributed.LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
            env={v: str(threads) for v in _THREAD_VARIABLES}, silence_logs=40)
        client = distributed.Client(cluster)
    else:
        try:
            client = distributed.Client(scheduler, timeout="30s")
        except OSError as exc:     # TimeoutError, connection refused
            raise MeshkitError(f"cannot connect to the Dask scheduler {scheduler}: "
                               f"{' '.join(str(exc).split()) or type(exc).__name__}") from None
        threads = 1
    try:
        futures = {}
        for i, task in enumerate(tasks):
            key = f"meshkit-batch-{task['job']}-{i}-{os.urandom(4).hex()}"
            fut = client.submit(_dask_task, task, timeout, threads, key=key, pure=False)
            futures[fut.key] = (fut, task)
        for fut in distributed.as_completed([f for f, _ in futures.values()]):
            task = futures[fut.key][1]
            if fut.status == "finished":
                emit(fut.result())
            else:
                try:
                    exc = fut.exception()
                except Exception as e:  # noqa: BLE001 - cancelled futures raise here
                    exc = e
                emit(_record(task, "error", error_type=type(exc).__name__,
                             error=_error_text(exc) if exc is not None else fut.status))
            fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------------------------------
# manifest


def _read_manifest(path):
    """Last record per input of an existing manifest (unreadable lines are ignored: a crash
    can cut the last line)."""
    last = {}
    if path is None or not os.path.exists(path):
        return last
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            try:
                rec = json.loads(line)
                last[rec["input"]] = rec
            except (ValueError, KeyError, TypeError):
                continue
    return last


def run(inputs, operation, *, out_dir, options=None, workers=None, scheduler=None,
        resume=True, manifest=None, timeout=None, progress=True, on_record=None):
    """Run one operation over many mesh files.

    Parameters
    ----------
    inputs : str, Path or sequence of them
        Files, folders (searched recursively for .obj, .off, .ply, .stl) and glob patterns;
        local paths or fsspec URLs. See :func:`discover`.
    operation : {"simplify", "remesh", "subdivide", "info"}
        ``info`` writes a JSON report (counts, topology, edge lengths, minimum angle) per file.
    out_dir : str or Path
        Outputs mirror the input tree here (a local folder or an fsspec URL).
    options : dict, optional
        The operation's keyword arguments (``mk.simplify``: ``ratio``, ``target_faces``,
        ``max_error``, ``placement``, ...; ``mk.remesh``: ``edge_length``, ``iterations``, ...;
        subdivide: ``scheme``, ``levels``, ``weights``, ``boundary``, ``crease_rule``,
        ``triangulate``), plus ``repair`` (read non-manifold files with repair), ``format``
        (output format: obj, off, ply, stl; default: the input's), ``binary`` (PLY/STL/OFF
        encoding) and, for simplify, ``samples`` (surface samples of the Hausdorff estimate,
        default 100000, 0 skips it).
    workers : int, optional
        Worker processes (default: the number of CPUs, at most the number of files). ``0``
        runs the files one after another in this process (no time limit then).
    scheduler : {None, "local"} or str, optional
        None: the local process pool. ``"local"``: a ``distributed.LocalCluster`` of
        ``workers`` processes, one thread each. ``"tcp://host:port"``: that Dask scheduler.
    resume : bool
        Skip a file whose last manifest record for the same operation and options says ok (or
        skipped) and whose output exists.
    manifest : str or Path, optional
        The JSON-lines manifest (appended to). Default ``out_dir/manifest.jsonl`` for a local
        ``out_dir``; required with a URL ``out_dir``.
    timeout : float, optional
        Seconds one file may take; past that its worker is killed and the file is recorded as
        an error (``error_type`` ``"Timeout"``).
    progress : bool
        Progress bars (files, and input faces done) on stderr; tqdm hides them when stderr is
        not a terminal.
    on_record : callable, optional
        ``on_record(record)`` in this process as each file finishes, after its manifest line
        is written.

    Returns
    -------
    BatchReport

    Raises
    ------
    InvalidInputError
        Unknown operation or option, a bad option value (the operation's own
        ``check_options``), a scheduler other than None, ``"local"`` or ``tcp://host:port``,
        an input glob or folder with no mesh file, inputs that all lie under ``out_dir``, two
        inputs that map to the same output, ``timeout`` with ``workers=0``, a missing
        manifest path.
    MissingDependencyError
        A Dask scheduler without dask and distributed installed (the ``meshkit[dask]``
        extra), or a URL without fsspec; raised before anything is written.

    Notes
    -----
    Failures of single files (MeshIOError, NonManifoldError, a timeout, a worker that dies)
    never raise: they are in the records. Outputs are written atomically (temporary file and
    rename), so an interrupted batch leaves only complete outputs; manifest lines are
    appended, flushed and fsynced one by one as files finish, so a crash loses no finished
    record and ``resume`` picks up where the batch stopped.
    """
    t0 = time.perf_counter()
    options = _check_options(operation, options)
    if timeout is not None and timeout <= 0:
        raise InvalidInputError("timeout must be > 0 seconds")
    if workers is not None and workers < 0:
        raise InvalidInputError("workers must be >= 0")
    if workers == 0 and timeout is not None:
        raise InvalidInputError("a timeout needs worker processes (workers >= 1)")
    check_scheduler(scheduler)
    if scheduler is not None:
        _dask()                     # a missing extra fails before any folder or manifest exists
    out_dir = os.fspath(out_dir)
    if not _is_url(out_dir):
        out_dir = os.path.abspath(out_dir)
    if manifest is None:
        if _is_url(out_dir):
            raise InvalidInputError("give a local manifest path with a URL out_dir")
        manifest = os.path.join(out_dir, "manifest.jsonl")
    manifest = os.path.abspath(os.fspath(manifest))
    job = _job_id(operation, options)

    pairs = discover(inputs, exclude=None if _is_url(out_dir) else out_dir)
    tasks, outputs = [], {}
    for src, rel in pairs:
        out = _join(out_dir, _output_rel(rel, operation, options.get("format")))
        if out in outputs:
            raise InvalidInputError(f"{src} and {outputs[out]} would both be written to {out}; "
                                    f"give a different format or separate batches")
        outputs[out] = src
        tasks.append({"input": src, "output": out, "operation": operation,
                      "options": options, "job": job})

    previous = _read_manifest(manifest) if resume else {}
    records = {}
    todo = []
    for task in tasks:
        prev = previous.get(task["input"])
        if (prev is not None and prev.get("status") in ("ok", "skipped")
                and prev.get("job") == job and prev.get("output") == task["output"]
                and _exists(task["output"])):
            keep = {k: prev.get(k) for k in ("faces_in", "faces_out", "hausdorff_max",
                                             "hausdorff_mean")}
            records[task["input"]] = _record(task, "skipped", seconds=0.0, **keep)
        else:
            todo.append(task)

    if not _is_url(out_dir):
        os.makedirs(out_dir, exist_ok=True)
    os.makedirs(os.path.dirname(manifest), exist_ok=True)
    from tqdm import tqdm

    disable = None if progress else True
    files_bar = tqdm(total=len(tasks), desc=f"{operation}", unit="file", file=sys.stderr,
                     disable=disable, leave=False, dynamic_ncols=True, position=0)
    faces_bar = tqdm(desc="input faces", unit=" faces", unit_scale=True, file=sys.stderr,
                     disable=disable, leave=False, dynamic_ncols=True, position=1)
    with open(manifest, "a", encoding="utf-8") as fh:
        def emit(rec):
            fh.write(json.dumps({k: rec.get(k) for k in MANIFEST_FIELDS}) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
            records[rec["input"]] = rec
            files_bar.update(1)
            if rec.get("faces_in"):
                faces_bar.update(rec["faces_in"])
            files_bar.set_postfix(failed=sum(r["status"] == "error"
                                             for r in records.values()), refresh=False)
            if on_record is not None:
                on_record(rec)

        try:
            for task in tasks:
                if task["input"] in records:
                    emit(records[task["input"]])
            n = len(todo) if workers is None else workers
            n = min(n, os.cpu_count() or 1) if workers is None else n
            if not todo:
                pass
            elif scheduler is not None:
                _run_dask(todo, scheduler, max(1, n), timeout, emit)
            elif n == 0:
                _run_serial(todo, emit)
            else:
                _run_pool(todo, min(n, len(todo)), timeout, emit)
        finally:
            files_bar.close()
            faces_bar.close()
    return BatchReport(records=[records[t["input"]] for t in tasks if t["input"] in records],
                       manifest=manifest, seconds=time.perf_counter() - t0)
