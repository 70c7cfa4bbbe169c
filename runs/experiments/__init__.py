"""Experiments: a trial, trials in lockstep, open-loop and angular courses, videos;
library functions that take a config and return results. They never import
runs.execution: the studies that run trials on its pool are in runs.fidelity."""
