"""Benchmarks against the baselines a user would otherwise write (``ilc bench``, ``make bench``).

Not runtime: nothing in :mod:`ilc` imports this package except the thin ``ilc bench`` entry.
"""
