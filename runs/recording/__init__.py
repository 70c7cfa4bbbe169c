"""Recording: Rerun logs, videos of trials and figures."""
