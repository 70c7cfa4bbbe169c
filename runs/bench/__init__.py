"""Benchmarks: ``synvis bench``."""
