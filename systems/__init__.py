"""Drake scenario YAML files (installed as vpa_drake.systems)."""
