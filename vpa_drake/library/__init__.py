"""The motion library: sources, the committed split, checks and the build (`vpa library`).

Public API (imported on first use): `build_library(output, config)`, `library_clips(folder, split)` (build.py);
`load_split(path=None)` (split.py: the held-out groups that no learned stage trains on); `check_clip(motion)`
(checks.py).
"""

from __future__ import annotations

from vpa_drake.lazy import lazy_exports

_EXPORTS = {"build_library": "build", "library_clips": "build", "load_split": "split", "check_clip": "checks"}
__getattr__, __all__ = lazy_exports(__name__, _EXPORTS)
