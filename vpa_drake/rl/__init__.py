"""vpa_drake.rl."""
