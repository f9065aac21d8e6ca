"""The plan form reloaded with what the browser typed: a profile read on /wind goes to the
plan form (issue 15, point 7), and the form is shown in the other unit system (point 4).

``POST /form/from-wind``: the /wind result's "Use this wind on the plan form" button sends
the profile as read (``wind_json``, the plan's ``wind`` block) and the plan form's fields as
this browser tab last left them (``form_values``: static/form_memory.js keeps them in the
tab's sessionStorage; none: the built-in example). The plan form opens with that profile in
its wind table and the rest of the plan kept (app.web.forms.with_wind). Nothing runs and
nothing is stored: the RSO checks the table, then presses Assess.

``POST /form/units``: the form's "Show in metric / US units" button (and, with JavaScript,
the footer's switch on the form page) sends the typed form with ``units_to``; the form comes
back with every number converted (app.web.form_units.switched) and the browser's choice kept
(the ``rso_units`` cookie). Nothing runs and nothing is stored.
"""

from __future__ import annotations

import json
from typing import Any

from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, Response

from app import jsonsafe
from app.errors import FieldError, PlanError, validate
from app.examples import example_plan
from app.schemas.plan import Wind
from app.web import forms, unitsys
from app.web.auth import page_form
from app.web.pages import read_form, render_error_page, render_plan_form

router = APIRouter(include_in_schema=False)

MAX_FIELDS = 2000
MAX_VALUE_CHARS = 200_000


def kept_values(text: str) -> dict[str, str] | None:
    """The form's fields as the browser kept them: a JSON object of names to strings
    (anything else, or too large, is not a form: None, and the example is used)."""
    if not text.strip():
        return None
    try:
        data: Any = json.loads(text)
    except ValueError:
        return None
    if not isinstance(data, dict) or not data or len(data) > MAX_FIELDS:
        return None
    values = {
        str(k)[:100]: v for k, v in data.items() if isinstance(v, str) and len(v) <= MAX_VALUE_CHARS
    }
    values.pop("csrf_token", None)
    return values or None


@router.post("/form/from-wind", response_class=HTMLResponse)
async def form_from_wind(request: Request) -> Response:
    form = await page_form(request, login=False)
    try:
        text = form.get("wind_json")
        if not isinstance(text, str) or not text.strip():
            raise PlanError.single("wind_json", "no profile was sent: read one on /wind first")
        wind = validate(Wind, jsonsafe.loads(text, "wind_json"))
    except PlanError as exc:
        return render_error_page(request, 422, "The profile did not reach the form", exc.errors)
    raw = form.get("form_values")
    kept = kept_values(raw if isinstance(raw, str) else "")
    system = unitsys.for_request(request).system
    values = kept if kept is not None else forms.form_from_plan(example_plan(), system).values
    state = forms.with_wind(values, wind.model_dump(mode="json", exclude_none=True))
    where = "your plan as last typed in this tab" if kept else "the example plan"
    source = wind.source or f"{len(wind.levels)} levels"
    state.notes = [
        f"The profile read on the wind page ({source}) is in the wind table, with {where}: "
        "check them, then Assess."
    ]
    state.notes += list(wind.notes or [])
    return render_plan_form(request, state)


@router.post("/form/units", response_class=HTMLResponse)
async def form_in_units(request: Request) -> Response:
    """The typed form in the system of ``units_to`` (us or metric), numbers converted."""
    form = await page_form(request, login=False)
    values, _uploads, _errors = await read_form(form)
    target = values.pop("units_to", "")
    if target not in unitsys.SYSTEMS:
        errors = [FieldError("units_to", "choose us or metric")]
        return render_error_page(request, 422, "No such unit system", errors)
    units = unitsys.Units(target)  # type: ignore[arg-type]
    switched = forms.switched(values, units.system)
    state = forms.FormState(values=switched, wind_rows=forms.wind_rows_in(switched) or [0])
    return unitsys.remember(render_plan_form(request, state), units)
