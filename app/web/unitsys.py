"""The unit system the pages speak (US or metric), chosen once: the server's setting
(``RSO_UNITS``), overridden per browser by the ``rso_units`` cookie (set by the pages'
unit switch: the results page's button, or ``GET /units/{system}`` from any page's footer).
The API always answers in SI; only what a page shows is converted.

The formatters themselves are :class:`app.quantities.Units` (the data pack PDF uses them
too); this module adds the request side (which system), the page's words for a service's
sentence (:func:`words`: numbers in the chosen units, plan paths as the form's labels, a
rule id as its words) and the saved-plan pages' error lines (:func:`error_line`).
"""

from __future__ import annotations

import re
from urllib.parse import urlsplit

from fastapi import APIRouter, Request, Response
from fastapi.responses import RedirectResponse
from markupsafe import Markup, escape

from app.quantities import MILE, SYSTEMS, System, Units, key_words, split_rule_id
from app.web import forms

__all__ = ["COOKIE", "MILE", "SYSTEMS", "System", "Units", "chosen", "remember", "words"]

COOKIE = "rso_units"

router = APIRouter(tags=["pages"])


def chosen(request: Request, default: str, form_choice: str | None = None) -> Units:
    """The system for this response: a switch just pressed, else the browser's cookie,
    else the server's setting."""
    for candidate in (form_choice, request.cookies.get(COOKIE), default):
        if candidate in SYSTEMS:
            return Units(candidate)  # type: ignore[arg-type]
    return Units("us")


def for_request(request: Request) -> Units:
    """:func:`chosen` with the app's own setting (for pages that have no switch of their
    own; a test app without settings speaks US)."""
    settings = getattr(request.app.state, "settings", None)
    return chosen(request, getattr(settings, "units", "us"))


def remember(response: Response, units: Units) -> Response:
    """Keep the browser's choice (a year; not a secret, readable by the pages)."""
    response.set_cookie(COOKIE, units.system, max_age=365 * 86400, samesite="lax")
    return response


def _local(path: str | None) -> str:
    """Only a path of this app: never an address elsewhere (no open redirect)."""
    if not path or not path.startswith("/") or path.startswith("//") or "\\" in path:
        return "/"
    parts = urlsplit(path)
    if parts.scheme or parts.netloc:
        return "/"
    return path


@router.get("/units/{system}", include_in_schema=False)
def switch(system: str, request: Request) -> Response:
    """The footer's switch: keep the browser's choice and go back to the page it was on
    (a display preference only: nothing is computed or written on the server)."""
    back = _local(request.query_params.get("next"))
    if system not in SYSTEMS:
        return RedirectResponse(back, 303)
    return remember(RedirectResponse(back, 303), Units(system))  # type: ignore[arg-type]


# -- a service's sentence on a page ------------------------------------------------------


# A warning's leading model name ("drift: ...") as the page's heading word for it, and
# what the model is (the heading's title).
SOURCES = {
    "drift": ("Descent drift", "from the descent drift under the chutes"),
    "ballistic": ("Ballistic range", "from the ballistic ranges of a failed flight"),
    "sky": ("Sky", "from the weather and the waiver's sky rules"),
}
_SOURCE = re.compile(r"^(" + "|".join(SOURCES) + r"): (?=\S)")
# A citation of the project's manual ("docs/model.md section 4"), with what joins it to
# the sentence: alone in brackets, first or last in brackets, or a bare clause.
_DOC = r"docs/[\w-]+\.md(?: sections? \d+(?:(?:, | and |-)\d+)*)?"
_CITATION = re.compile(rf"\s*\(({_DOC})\)|\(({_DOC});\s*|;\s*({_DOC})(?=\))|[,;]?\s*\b({_DOC})")


# A METAR's visibility bound in metres ("more than 10,000 m"): a long distance (km, so that
# a US page says mi, not 32,810 ft).
_VISIBILITY_M = re.compile(r"(visibility (?:more|less) than )(\d[\d,]*) m\b")
# A rule's comparison sign and a sum in words.
_SIGNS = {
    " >= ": " at least ",
    " <= ": " at most ",
    "site + apogee": "the site's elevation plus apogee",
    "max surface wind not computed": (
        "the largest surface wind for the nearest dwelling (the one that weathercocks the "
        "rocket to the largest launch angle) is not computed"
    ),
}


# A length of four digits or more without its thousands separators ("39000 ft").
_BARE_THOUSANDS = re.compile(r"(?<![\d.,])(\d{4,})(?= (?:ft|m)\b)")


def _plain(text: str) -> str:
    """A rule's signs and a sum as words, a visibility in metres as km, a length's
    thousands separated ("39,000 ft"), before the units."""
    for sign, word in _SIGNS.items():
        text = text.replace(sign, word)
    text = _BARE_THOUSANDS.sub(lambda m: f"{int(m.group(1)):,}", text)
    return _VISIBILITY_M.sub(
        lambda m: f"{m.group(1)}{float(m.group(2).replace(',', '')) / 1000:g} km", text
    )


def _citations(text: str) -> tuple[str, list[str]]:
    """``text`` without its citations of docs files, and the citations."""
    cited: list[str] = []

    def cut(match: re.Match[str]) -> str:
        cited.append(next(g for g in match.groups() if g))
        return "(" if match.group(0).startswith("(") and match.group(2) else ""

    return _CITATION.sub(cut, text), cited


def words(units: Units, message: object) -> Markup:
    """A service's message as a page shows it: plan paths as the form's labels, every
    "number unit" in ``units``, a safety code's id replaced by its rule's words (the id
    kept in a title attribute), a leading model name ("drift: ") as a heading word
    ("Descent drift:"), a citation of the manual ("docs/model.md section 4") out of the
    sentence into a "why" mark's title. The API keeps the message as it is."""
    text = forms.in_form_words(str(message or ""))
    rule_id, text = split_rule_id(text)
    source = _SOURCE.match(text)
    if source:
        text = text[source.end() :]
    text, cited = _citations(_plain(key_words(text)))
    body = str(escape(units.text(text)))
    if cited:
        why = escape("Explained in the manual: " + "; ".join(dict.fromkeys(cited)))
        body += f' <small class="why" title="{why}">why?</small>'
    if source:
        heading, what = SOURCES[source.group(1)]
        body = f'<strong class="source" title="{escape(what)}">{heading}:</strong> {body}'
    if rule_id is None:
        return Markup(body)
    head, sep, rest = body.partition(": ")
    return Markup(f'<span class="rule" title="{escape(rule_id)}">{head}</span>{sep}{rest}')


def code_number(units: Units, value: object, unit: str) -> str:
    """A safety code's limit or compared value (SI, in the check's ``unit``) in ``units``."""
    if not isinstance(value, int | float) or isinstance(value, bool):
        return "–"
    if unit == "m":
        return units.distance(value) if units.us else units.height(value)
    if unit == "m/s":
        return units.surface_wind(value)
    return f"{value:,.{0 if abs(value) >= 100 else 1}f} {unit}".strip()


def rule_words(units: Units, rule_id: str, rule: str) -> Markup:
    """A safety code's rule in words (its id in the title attribute)."""
    text = escape(units.text(_plain(rule[:1].upper() + rule[1:])))
    return Markup(f'<span class="rule" title="{escape(rule_id)}">{text}</span>')


# The saved-plan pages' own fields (not plan paths): the words their forms show.
PAGE_FIELDS = {
    "plan": "The plan",
    "plan_json": "The plan",
    "name": "Name",
    "file": "File",
    "status": "Decision",
    "role": "Role",
    "note": "Note",
    "supersedes": "Supersedes",
    "wind_text": "The day's wind",
    "wind_format": "Wind format",
    "wind": "The day's wind",
    "station": "Station",
    "launch_time": "Launch time (UTC)",
    "lat": "Latitude",
    "lon": "Longitude",
    "east_m": "East of the pad (m)",
    "north_m": "North of the pad (m)",
    "source": "Source",
    "landing_note": "Note",
    "hours": "Hours",
    "date": "Date",
    "models": "Models",
    "ensemble": "Ensemble",
    "metar_text": "METAR or TAF",
    "metar_time": "Time",
    "body": "The request",
    "signature": "Signature",
    "service": "The forecast service",
}
# An exception's class name before its words ("(ConnectError: the laptop may be
# offline)"): not the RSO's.
_EXCEPTION = re.compile(r"\b[A-Z][A-Za-z]*(?:Error|Exception|Timeout): ")
_ROW = re.compile(r"^(?:wind\.)?levels\.(\d+)\.([a-z_]+)$")


def field_words(field: str) -> str:
    """An error's field as the page's words: a page field's label, a plan path's form
    label, a wind level counted from 1 ("Wind row 3, speed"), else the path in words."""
    if field in PAGE_FIELDS:
        return PAGE_FIELDS[field]
    if field.startswith("plan."):  # a pasted plan's own field (the window's, the season's)
        inner = field_words(field.removeprefix("plan."))
        return f"The plan's {inner[:1].lower()}{inner[1:]}"
    row = _ROW.match(field)
    if row:
        return f"Wind row {int(row.group(1)) + 1}, {row.group(2).replace('_', ' ')}"
    label = forms.in_form_words(field)
    if label != field and label.startswith('"') and label.endswith('"'):
        return label.strip('"')
    words_ = field.replace(".", " ").replace("_", " ").strip()
    return words_[:1].upper() + words_[1:]


def error_line(units: Units, field: str, message: str) -> Markup:
    """One line of a page's error list: the field in words, the message in the form's
    words and units (no validator phrase, no plan path)."""
    text = units.text(forms.page_message(None, message))
    if text == "required":  # a validator's bare word
        text = "missing from the pasted plan" if field.startswith("plan.") else "missing"
    text = _EXCEPTION.sub("", text)
    return Markup(f"<strong>{escape(field_words(field))}</strong>: {escape(text)}")
