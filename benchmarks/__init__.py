"""Benchmarks of ``orientation`` against ``scipy.spatial.transform``.

``python -m benchmarks`` (or ``make bench``) times every operation of :data:`ops.OPS`
(the entries of the one registry of operations, tests/registry.py, that have a scipy pair)
at N = 1 (a single rotation), 1 000 and 1 000 000 rotations, compares the time of a
memory-bound operation with a plain numpy copy of the same traffic, and measures the
cold start of a whole process. ``python -m benchmarks --quick`` runs a fast subset.

The same pairs drive ``tests/test_benchmarks_smoke.py``, which runs every one at tiny
sizes and checks that both libraries agree.
"""
