"""The fidelity study: Table II, the open-loop claims, calibration, sensitivity,
explanations and the named modelling profiles."""
