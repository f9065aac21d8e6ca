"""The data pack's files of a stored assessment (the PDF, the zones picture) and the decision
that signs one with the PDF's SHA-256 (docs/launch-day.md). The content is
app/services/datapack.py, the drawing app/services/datapack_pdf.py: this module sits above
both, so neither imports the other's caller. The drawing module is imported in the functions
that draw: matplotlib's PDF backend (about 1.6 s of imports) loads at the first pack asked
for, not at every start of the app."""

from __future__ import annotations

from app.quantities import Units
from app.schemas.store import DecisionIn
from app.services.datapack import US, Labels, datapack_sha256
from app.services.plans import require_assessment, require_plan
from app.store import DecisionRow, Store

# -- from the store ----------------------------------------------------------------------


def pdf_for(store: Store, assessment_id: str, units: Units = US, labels: Labels = None) -> bytes:
    """The data pack PDF of a stored assessment in ``units`` (NotFound when there is none);
    ``labels`` names plan paths in its findings (the web passes the form's labels)."""
    from app.services.datapack_pdf import render_pdf

    row = require_assessment(store, assessment_id)
    plan = require_plan(store, row.plan_id)
    return render_pdf(row, plan.name, units, labels)


def png_for(store: Store, assessment_id: str, units: Units = US) -> bytes:
    from app.services.datapack_pdf import zones_png

    return zones_png(require_assessment(store, assessment_id), units=units)


def sign(
    store: Store,
    assessment_id: str,
    decision: DecisionIn,
    units: Units = US,
    labels: Labels = None,
) -> DecisionRow:
    """Record ``decision`` with the SHA-256 of the data pack PDF it signs: the PDF in
    ``units`` with ``labels``, the one the page offered (made first: an unknown assessment
    is NotFound before anything is written)."""
    digest = datapack_sha256(pdf_for(store, assessment_id, units, labels))
    d = decision
    return store.add_decision(
        assessment_id, d.status, d.name, d.role, d.note, d.supersedes, datapack_sha256=digest
    )
