"""One date-time input style for every page (issue 15, point 7).

A date-time is typed in a text field stating UTC, in one format, ``YYYY-MM-DD HH:MM``
(24-hour clock), with the same help text on every page (templates/_datetime.html); a value
the app shows back is written the same way. The ISO 8601 form an API answer carries
(``2026-06-13T11:00:00Z``) is read too, so a time copied from JSON works; anything else is
refused naming the field, with the format in words. A day alone is ``YYYY-MM-DD`` (UTC).

Why not ``<input type="datetime-local">``: a browser shows it in its own locale (12-hour
clocks, day/month order) and as local time, with no room to say UTC; the same field then
reads differently on two laptops.
"""

from __future__ import annotations

import re
from datetime import UTC, date, datetime

from app.errors import PlanError
from app.quantities import utc_moment

FORMAT = "YYYY-MM-DD HH:MM"
EXAMPLE = "2026-06-13 11:00"
HINT = f"UTC, as {FORMAT} (24-hour clock), e.g. {EXAMPLE}"
MESSAGE = f"give the time as {FORMAT} (UTC), e.g. {EXAMPLE}"
DAY_FORMAT = "YYYY-MM-DD"
DAY_HINT = f"a UTC day, as {DAY_FORMAT}, e.g. 2026-06-13"
DAY_MESSAGE = f"give the day as {DAY_FORMAT}, e.g. 2026-06-13"

_TYPED = re.compile(r"^\d{4}-\d{2}-\d{2}[ T]\d{2}:\d{2}(:\d{2}(\.\d+)?)?(Z|[+-]\d{2}:?\d{2})?$")


def parse_utc(text: str, field: str) -> datetime | None:
    """A typed time in UTC (None when empty); PlanError on ``field`` otherwise."""
    text = text.strip()
    if not text:
        return None
    if not _TYPED.match(text):
        raise PlanError.single(field, f"{MESSAGE} (not {text!r})")
    try:
        moment = datetime.fromisoformat(text.replace("Z", "+00:00"))
    except ValueError:
        raise PlanError.single(field, f"{MESSAGE} ({text!r} is no such time)") from None
    return moment.replace(tzinfo=UTC) if moment.tzinfo is None else moment.astimezone(UTC)


def iso_utc(text: str, field: str) -> str | None:
    """The typed time as the API writes it (``2026-06-13T11:00:00Z``), or None."""
    moment = parse_utc(text, field)
    return None if moment is None else moment.isoformat().replace("+00:00", "Z")


def parse_day(text: str, field: str) -> date | None:
    text = text.strip()
    if not text:
        return None
    if not re.fullmatch(r"\d{4}-\d{2}-\d{2}", text):
        raise PlanError.single(field, f"{DAY_MESSAGE} (not {text!r})")
    try:
        return date.fromisoformat(text)
    except ValueError:
        raise PlanError.single(field, f"{DAY_MESSAGE} ({text!r} is no such day)") from None


def shown(value: object) -> str:
    """A time as the pages write it back into a field (``YYYY-MM-DD HH:MM``, UTC); a text
    that is not a time is shown as it is (so a wrong entry stays for the user to fix)."""
    if value is None or value == "":
        return ""
    moment = utc_moment(value)
    return str(value) if moment is None else moment.strftime("%Y-%m-%d %H:%M")
