"""meshkit batch: one operation over many mesh files, on a process pool or a Dask cluster."""

import argparse
import sys

from . import info, remesh, simplify, subdivide

HELP = "run simplify, remesh, subdivide or info over many files (process pool or Dask)"
DESCRIPTION = (
    "Run OPERATION on every mesh of INPUTS (files, folders searched recursively for .obj, "
    ".off, .ply and .stl, glob patterns, or fsspec URLs) and write the outputs under --out, "
    "mirroring the input tree. The operation takes the same options as its single-file "
    "command (see 'meshkit batch OPERATION --help'). Files run in parallel in worker "
    "processes (--workers, default: one per CPU), or on Dask with --scheduler local (a "
    "LocalCluster) or --scheduler tcp://host:8786 (needs meshkit[dask]). A file that fails "
    "(malformed, non-manifold without --repair, over --timeout-per-file) is recorded and the "
    "others go on. Every finished file appends one JSON line to the manifest (default "
    "OUT/manifest.jsonl); a rerun skips the files already done (unless --no-resume). Exit "
    "status 0 when every file succeeded, 1 when some failed.")
EXAMPLES = """examples:
  meshkit batch simplify scans/ --out scans_10pc --ratio 0.1
  meshkit batch simplify 'parts/**/*.stl' --out low --faces 5000 --format ply --workers 4
  meshkit batch remesh cad/ --out iso --feature-angle 40 --timeout-per-file 600
  meshkit batch subdivide cages/ --out smooth --scheme catmull-clark --levels 2
  meshkit batch info dataset/ --out reports                       # one JSON report per file
  meshkit batch simplify s3://bucket/scans/ --out s3://bucket/low/ --ratio 0.05 \\
      --scheduler tcp://scheduler:8786 --manifest low.jsonl
"""

# operation -> (single-file command module, its options that batch does not take)
OPERATIONS = {"simplify": (simplify, {"json"}), "remesh": (remesh, {"json"}),
              "subdivide": (subdivide, {"json"}), "info": (info, {"json"})}
# command-line dest -> keyword of the public function
_RENAMED = {"faces": "target_faces"}


class _OptionsOnly:
    """Stands in for an argparse parser while a single-file command's ``add_arguments`` runs:
    passes its options through, drops its positional IN/OUT (and the options in ``skip``),
    and remembers the dests it added."""

    def __init__(self, parser, target, skip, dests):
        self._parser, self._target, self._skip, self._dests = parser, target, skip, dests

    def add_argument(self, *names, **kw):
        if not names or not names[0].startswith("-"):
            return None
        action = argparse.ArgumentParser(add_help=False).add_argument(*names, **kw)
        if action.dest in self._skip:
            return None
        action = self._target.add_argument(*names, **kw)
        self._dests.append(action.dest)
        return action

    def add_argument_group(self, *args, **kw):
        # a group of the parser itself (argparse deprecates groups inside groups)
        return _OptionsOnly(self._parser, self._parser.add_argument_group(*args, **kw),
                            self._skip, self._dests)

    def add_mutually_exclusive_group(self, **kw):
        return _OptionsOnly(self._parser, self._target.add_mutually_exclusive_group(**kw),
                            self._skip, self._dests)


def _add_batch_arguments(p):
    p.add_argument("inputs", metavar="INPUTS", nargs="+",
                   help="mesh files, folders (recursive), glob patterns or fsspec URLs")
    g = p.add_argument_group("batch")
    g.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (or URL); outputs mirror the input tree")
    g.add_argument("--format", choices=["obj", "off", "ply", "stl"],
                   help="output format (default: each input's own)")
    g.add_argument("--workers", type=int, metavar="N",
                   help="worker processes (default: one per CPU; 0: one file after another "
                        "in this process)")
    g.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on Dask: 'local' starts a LocalCluster of --workers processes, "
                        "tcp://host:8786 connects to a running scheduler")
    g.add_argument("--manifest", metavar="FILE",
                   help="JSON-lines manifest, appended to (default: OUT/manifest.jsonl)")
    g.add_argument("--timeout-per-file", type=float, metavar="S",
                   help="seconds a file may take; its worker is then killed and the file "
                        "recorded as failed")
    g.add_argument("--no-resume", dest="resume", action="store_false",
                   help="redo files that an earlier run of the same job finished")


def add_arguments(p):
    sub = p.add_subparsers(dest="operation", metavar="OPERATION")
    sub.required = True
    for name, (module, skip) in OPERATIONS.items():
        op = sub.add_parser(
            name, help=module.HELP, formatter_class=argparse.RawDescriptionHelpFormatter,
            description=f"meshkit batch {name}: {module.HELP}, over many files.",
            epilog=EXAMPLES)
        _add_batch_arguments(op)
        dests = []
        module.add_arguments(_OptionsOnly(op, op.add_argument_group(f"{name} options"), skip,
                                          dests))
        op.set_defaults(op_dests=tuple(dests), parser=op)


def options_of(args):
    """The ``options`` dict of :func:`meshkit.batch.run` from parsed arguments (None values,
    i.e. options not given, are left out so the function's defaults apply)."""
    opts = {}
    for dest in args.op_dests:
        value = getattr(args, dest)
        if value is not None:
            opts[_RENAMED.get(dest, dest)] = value
    if args.format:
        opts["format"] = args.format
    return opts


def _check(args):
    from ._common import UsageError

    if args.workers is not None and args.workers < 0:
        raise UsageError("--workers must be >= 0")
    if args.timeout_per_file is not None and args.timeout_per_file <= 0:
        raise UsageError("--timeout-per-file must be > 0")
    if args.timeout_per_file is not None and args.workers == 0:
        raise UsageError("--timeout-per-file needs worker processes (--workers >= 1)")
    from meshkit.batch import check_scheduler
    from meshkit.errors import InvalidInputError

    try:
        check_scheduler(args.scheduler)
    except InvalidInputError:
        raise UsageError(f"--scheduler {args.scheduler}: must be 'local' or "
                         f"tcp://host:port") from None
    check_args = getattr(OPERATIONS[args.operation][0], "check_args", None)
    if check_args is not None:
        check_args(args)     # the single-file command's checks and messages

def run(args):
    from meshkit import batch

    _check(args)
    report = batch.run(args.inputs, args.operation, out_dir=args.out,
                       options=options_of(args), workers=args.workers,
                       scheduler=args.scheduler, resume=args.resume, manifest=args.manifest,
                       timeout=args.timeout_per_file)
    for rec in report.failed:
        print(f"failed: {rec['input']}: {rec['error_type']}: {rec['error']}", file=sys.stderr)
    print(f"batch {args.operation}: {len(report.records)} files: {report.n_ok} ok, "
          f"{report.n_skipped} skipped (done before), {report.n_failed} failed in "
          f"{report.seconds:.1f} s; manifest {report.manifest}")
    return 0 if report.all_ok else 1
