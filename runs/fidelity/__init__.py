"""The fidelity study: the open-loop claims, calibration, sensitivity, explanations
and the named modelling profiles."""
