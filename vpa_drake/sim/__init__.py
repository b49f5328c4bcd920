"""vpa_drake.sim."""
