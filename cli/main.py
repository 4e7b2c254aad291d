"""Entry point of the ``meshkit`` command.

Exit codes: 0 success, 1 bad input (one ``error: ...`` line on stderr, no traceback), 2 bad usage.
Set ``MESHKIT_DEBUG=1`` to see the traceback of an unexpected error.
"""

import argparse
import sys

from . import (batch, compare, convert, demo, info, remesh, simplify, subdivide, tessellate, uv,
               view)
from ._common import Terminated, UsageError, debug

COMMANDS = {
    "info": info,
    "convert": convert,
    "subdivide": subdivide,
    "simplify": simplify,
    "remesh": remesh,
    "compare": compare,
    "tessellate": tessellate,
    "uv": uv,
    "view": view,
    "demo": demo,
    "batch": batch,
}


def build_parser():
    parser = argparse.ArgumentParser(
        prog="meshkit",
        description="Half-edge geometry processing: inspect, convert, subdivide, simplify and "
                    "remesh polygon meshes.",
        epilog="Run 'meshkit COMMAND --help' for the options and examples of a command.")
    from meshkit import __version__

    parser.add_argument("--version", action="version", version=f"meshkit {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, module in COMMANDS.items():
        p = sub.add_parser(name, help=module.HELP, description=module.DESCRIPTION,
                           epilog=module.EXAMPLES,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(run=module.run, parser=p)
    return parser


def _on_sigterm(signum, frame):
    raise Terminated()


def main(argv=None):
    """Run the command line; returns the exit code (0 ok, 1 bad input, 2 bad usage, 130
    interrupted by SIGINT, 143 terminated by SIGTERM; both remove any partial output)."""
    import signal
    import threading

    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        try:
            parser = build_parser()
            args = parser.parse_args(argv)
        except KeyboardInterrupt:
            print("error: interrupted", file=sys.stderr)
            return 130
        except Terminated:
            print("error: terminated", file=sys.stderr)
            return 143
        return _run(args)
    finally:
        if previous is not None:
            signal.signal(signal.SIGTERM, previous)


def _run(args):
    try:
        return int(args.run(args) or 0)
    except Terminated:
        print("error: terminated", file=sys.stderr)
        return 143
    except UsageError as exc:
        args.parser.error(str(exc))
    except BrokenPipeError:
        # output piped into a reader that stopped early (| head): not an error
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # noqa: BLE001 - the CLI never shows a traceback by default
        from meshkit.errors import MeshkitError

        if debug():
            raise
        from meshkit._optional import EXTRAS, missing_message

        missing = isinstance(exc, ModuleNotFoundError) and (exc.name or "").split(".")[0] in EXTRAS
        if missing:     # an optional library imported without meshkit._optional.require
            print(f"error: {missing_message(exc.name, 'meshkit ' + args.command)}",
                  file=sys.stderr)
        elif isinstance(exc, MeshkitError):
            msg = " ".join(str(exc).split())
            print(f"error: {msg}", file=sys.stderr)
        elif isinstance(exc, OSError):
            msg = exc.strerror or " ".join(str(exc).split()) or type(exc).__name__
            print(f"error: {exc.filename}: {msg}" if exc.filename else f"error: {msg}",
                  file=sys.stderr)
        else:
            print(f"error: internal error ({type(exc).__name__}: {exc}); rerun with "
                  f"MESHKIT_DEBUG=1 for the traceback and please report it", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
