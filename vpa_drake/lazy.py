"""Public names of a subpackage imported on first use (PEP 562), so importing one module of it loads no more."""

from __future__ import annotations

import importlib
from collections.abc import Callable


def lazy_exports(package: str, exports: dict[str, str]) -> tuple[Callable[[str], object], list[str]]:
    """A module `__getattr__` that imports `package.<module>` for each public name (`exports`: name -> module),
    and the sorted `__all__`."""

    def __getattr__(name: str) -> object:
        if name in exports:
            return getattr(importlib.import_module(f"{package}.{exports[name]}"), name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return __getattr__, sorted(exports)
