"""Side-by-side benchmarks of meshkit against the anchor libraries (run ``python -m benchmarks``).

Every comparison is measured in one process, one implementation after the other on the same
input, as the median of several runs after a warm-up call (so numba compilation is excluded from
those numbers and reported separately as the cold start). Ratios are meshkit's time over the
other library's: below 1 means meshkit is faster.
"""
