"""Robot and scene descriptions and trained weights (installed as vpa_drake.models)."""
