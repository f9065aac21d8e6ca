"""Where the templates and static assets live, in a source checkout and in an installed wheel.

The project card puts templates/ and static/ at the top level of the repository. A wheel
carries them as data files under ``<prefix>/share/rso-planner``; a checkout (or an editable
install) uses the folders beside ``app/``.
"""

from __future__ import annotations

import sys
from pathlib import Path

_CHECKOUT = Path(__file__).resolve().parent.parent
_INSTALLED = Path(sys.prefix) / "share" / "rso-planner"


def _find(name: str) -> Path:
    for base in (_CHECKOUT, _INSTALLED):
        candidate = base / name
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(f"cannot find the {name}/ folder beside app/ or in {_INSTALLED}")


def templates_dir() -> Path:
    return _find("templates")


def static_dir() -> Path:
    return _find("static")


def plotly_js() -> Path:
    """plotly.min.js from the installed plotly package, so the pages work offline."""
    import plotly

    path = Path(plotly.__file__).resolve().parent / "package_data" / "plotly.min.js"
    if not path.is_file():
        raise FileNotFoundError(f"plotly.min.js not found in the plotly package at {path}")
    return path
