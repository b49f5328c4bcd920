"""vpa_drake.retarget."""
