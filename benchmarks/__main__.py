"""python -m benchmarks [--quick] [FAMILY ...]"""

import argparse
import platform
import sys
import time

from . import (bench_core, bench_operators, bench_remesh, bench_simplify, bench_subdivision,
               bench_tessellate)
from ._harness import print_groups

FAMILIES = {"core": bench_core, "operators": bench_operators,
            "subdivision": bench_subdivision, "simplify": bench_simplify,
            "remesh": bench_remesh, "tessellate": bench_tessellate}


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    p.add_argument("--quick", action="store_true", help="smaller inputs, fewer repeats")
    p.add_argument("families", nargs="*", choices=sorted(FAMILIES) + [[]], default=[],
                   metavar="FAMILY", help=f"subset of {', '.join(FAMILIES)}")
    args = p.parse_args(argv)
    names = args.families or list(FAMILIES)
    import numba
    import numpy

    print(f"meshkit benchmarks ({'quick' if args.quick else 'full'}) on {platform.node()}: "
          f"python {platform.python_version()}, numpy {numpy.__version__}, "
          f"numba {numba.__version__}, {time.strftime('%Y-%m-%d %H:%M')}")
    print()
    groups = []
    for name in names:
        groups.extend(FAMILIES[name].groups(args.quick))
    print_groups(groups)
    return 0


if __name__ == "__main__":
    sys.exit(main())
