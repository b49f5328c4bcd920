"""Humanoid-ActionNet: the MuJoCo tracking env, PPO teacher and DAgger student training, exported policies.

Public API (imported on first use, so `import vpa_drake.rl.config` does not load torch's training stack):
- `EnvConfig`, `TrainConfig`, `load_config(path)` (config.py): the typed training recipe (YAML, checked keys).
- `TrackingEnv(cfg, motions, seed)` (env.py): the vectorised env, rsl_rl's VecEnv contract; `MotionLibrary`
  (motion_lib.py).
- `load_policy(path)`, `export_policy(module, meta, path)` (export.py): policy files (.onnx with its .json metadata).
Modules named like their function (a package attribute would be shadowed by the submodule): `rl.train.train(cfg,
kind, resume=False)`, one training stage ("teacher" or "student"), checkpointed and resumable; `rl.track.track(
policy_path, motion_path, output_dir)`, one clip in MuJoCo judged by the shared verdict.
"""

from __future__ import annotations

from vpa_drake.lazy import lazy_exports

_EXPORTS = {
    "EnvConfig": "config",
    "TrainConfig": "config",
    "load_config": "config",
    "TrackingEnv": "env",
    "MotionLibrary": "motion_lib",
    "load_policy": "export",
    "export_policy": "export",
}
__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
