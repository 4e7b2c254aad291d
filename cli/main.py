"""Entry point of the ``meshkit`` command.

Exit codes: 0 success, 1 bad input (one ``error: ...`` line on stderr, no traceback), 2 bad usage.
Set ``MESHKIT_DEBUG=1`` to see the traceback of an unexpected error.
"""

import argparse
import sys

from . import compare, convert, info, remesh, simplify, subdivide, tessellate
from ._common import UsageError, debug

COMMANDS = {
    "info": info,
    "convert": convert,
    "subdivide": subdivide,
    "simplify": simplify,
    "remesh": remesh,
    "compare": compare,
    "tessellate": tessellate,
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


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.run(args) or 0)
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
        if isinstance(exc, MeshkitError):
            msg = " ".join(str(exc).split())
            print(f"error: {msg}", file=sys.stderr)
        elif isinstance(exc, OSError):
            print(f"error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        else:
            print(f"error: internal error ({type(exc).__name__}: {exc}); rerun with "
                  f"MESHKIT_DEBUG=1 for the traceback and please report it", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
