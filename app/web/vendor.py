"""plotly.js and its stylesheet, taken from the installed plotly package (nothing committed).

plotly.js normally injects its base CSS as a <style> element at run time, which the app's
Content-Security-Policy (``style-src 'self'``) blocks; without those rules the plot's SVG
layers stack instead of overlapping. :func:`plotly_css` lifts the same rules out of the
installed bundle (the object of selector -> declarations it feeds to ``addStyleRule``) and
serves them as a plain stylesheet, so the page stays strict and the plots still draw.
"""

from __future__ import annotations

import re
from functools import lru_cache

from app.paths import plotly_js

_STRING = r"(?:\"(?:[^\"\\]|\\.)*\"|'(?:[^'\\]|\\.)*')"
_PAIR = re.compile(rf"({_STRING})\s*:\s*({_STRING})")
_ANCHOR = '"X .main-svg"'


def _unquote(literal: str) -> str:
    return literal[1:-1].replace("\\'", "'").replace('\\"', '"')


@lru_cache(maxsize=1)
def plotly_css() -> str:
    """The base stylesheet of the installed plotly.js, as CSS text."""
    bundle = plotly_js().read_text(encoding="utf-8")
    anchor = bundle.find(_ANCHOR)
    start = bundle.rfind("={", 0, anchor)
    end = bundle.find("};", anchor)
    if anchor < 0 or start < 0 or end < 0:
        raise RuntimeError("cannot find plotly.js's base style rules in the installed bundle")
    rules = []
    for key, value in _PAIR.findall(bundle[start + 1 : end + 1]):
        selector = _unquote(key)
        selector = re.sub(r"^,", " ,", selector)
        selector = selector.replace("X", ".js-plotly-plot .plotly").replace("Y", ".plotly-notifier")
        rules.append(f"{selector} {{{_unquote(value)}}}")
    if len(rules) < 20:
        raise RuntimeError(f"only {len(rules)} plotly.js style rules found in the bundle")
    return "/* plotly.js base styles, from the installed package */\n" + "\n".join(rules) + "\n"


_MAPLIBRE_STYLE = re.compile(
    r'document\.getElementById\("([0-9a-f]{16,128})"\)\)\{var (\w+)=document\.createElement'
    rf'\("style"\);\2\.id="\1",\2\.textContent=({_STRING})'
)


@lru_cache(maxsize=1)
def maplibre_style() -> tuple[str, str]:
    """(element id, CSS) of the map library's stylesheet inside the installed plotly.js.

    plotly.js adds it as a <style> with that id unless an element with the id exists; the
    pages link it as a stylesheet under the same id, so nothing inline is needed.
    """
    match = _MAPLIBRE_STYLE.search(plotly_js().read_text(encoding="utf-8"))
    if match is None:
        raise RuntimeError("cannot find the map stylesheet in the installed plotly.js bundle")
    return match.group(1), _unquote(match.group(3))
