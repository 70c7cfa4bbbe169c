"""Composition of neural, render and arena: trials, experiments, CLI, benchmarks."""

__all__: list[str] = []
