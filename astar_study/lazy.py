"""Modules imported on their first use.

pandas takes 0.14 s of the package's 0.4 s import (measured with ``python -X importtime``)
and no search needs it, only the tables; so the modules use this ``pd`` instead of
``import pandas as pd``. The first attribute read imports pandas; later reads find it
in ``sys.modules``.
"""

from __future__ import annotations

import importlib


class _Lazy:
    """A module imported when an attribute is first read."""

    def __init__(self, name: str):
        self._name = name

    def __getattr__(self, attr: str):
        return getattr(importlib.import_module(self._name), attr)

    def __repr__(self) -> str:
        return f"<module {self._name!r}, imported on first use>"


pd = _Lazy("pandas")
