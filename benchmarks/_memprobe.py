"""Peak memory of one call, measured in a fresh interpreter.

``python -m benchmarks._memprobe MODULE FUNCTION JSON_ARGS``: ``MODULE.FUNCTION(*args)`` does the
setup (including a warm-up on a tiny input, so lazy imports and kernel loading are done) and
returns a zero-argument callable; the peak resident memory of its first call above the level
before it (Linux VmHWM after a reset) is printed in MB. A fresh process keeps allocator caches
of earlier runs from hiding the allocation.
"""

import importlib
import json
import sys

from ._harness import peak_memory_mb


def main():
    module, func, args = sys.argv[1], sys.argv[2], json.loads(sys.argv[3])
    fn = getattr(importlib.import_module(module), func)(*args)
    print(peak_memory_mb(fn))


if __name__ == "__main__":
    main()
