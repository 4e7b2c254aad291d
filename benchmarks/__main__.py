"""python -m benchmarks [--quick] [FAMILY ...] | cold [--quick] | --crossval | --scale [--quick]"""

import argparse
import platform
import sys
import time

from . import (bench_batch, bench_core, bench_operators, bench_remesh, bench_simplify,
               bench_subdivision, bench_tessellate, bench_uv)
from ._harness import print_groups

FAMILIES = {"core": bench_core, "operators": bench_operators,
            "subdivision": bench_subdivision, "simplify": bench_simplify,
            "remesh": bench_remesh, "tessellate": bench_tessellate, "uv": bench_uv,
            "batch": bench_batch}
# run only when named (fresh processes on an empty numba cache): benchmarks/bench_cold.py
SEPARATE = ("cold",)


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m benchmarks", description=__doc__)
    p.add_argument("--quick", action="store_true", help="smaller inputs, fewer repeats")
    p.add_argument("--crossval", action="store_true",
                   help="write docs/crossval.md (meshkit.crossval tables) instead")
    p.add_argument("families", nargs="*", choices=sorted(FAMILIES) + list(SEPARATE) + [[]],
                   default=[], metavar="FAMILY",
                   help=f"subset of {', '.join(FAMILIES)}; or cold (first-run compile times)")
    p.add_argument("--scale", action="store_true",
                   help="read -> simplify -> write of 1M, 4M and 10M triangles: time and peak "
                        "memory per triangle (benchmarks/bench_scale.py)")
    args = p.parse_args(argv)
    if args.crossval:
        from . import bench_crossval

        bench_crossval.write()
        return 0
    cold = "cold" in args.families
    names = [n for n in args.families if n != "cold"] or ([] if cold else list(FAMILIES))
    import numba
    import numpy

    print(f"meshkit benchmarks ({'quick' if args.quick else 'full'}) on {platform.node()}: "
          f"python {platform.python_version()}, numpy {numpy.__version__}, "
          f"numba {numba.__version__}, {time.strftime('%Y-%m-%d %H:%M')}")
    print()
    if args.scale:
        from . import bench_scale

        return bench_scale.main(args.quick)
    if cold:
        from . import bench_cold

        bench_cold.main(args.quick)
        if not names:
            return 0
        print()
    groups = []
    for name in names:
        groups.extend(FAMILIES[name].groups(args.quick))
    print_groups(groups)
    return 0


if __name__ == "__main__":
    sys.exit(main())
