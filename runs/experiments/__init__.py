"""Experiments: a trial, open-loop and angular courses, Table II, videos; library
functions that take a config and return results."""
