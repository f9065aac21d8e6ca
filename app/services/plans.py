"""Saved plans: stage-2 assessments, the record, export and import.

The one place that wires the store to the assess service. An assessment keeps the exact
plan it ran (``input``: the saved plan with the day's ``wind`` and ``launch_time``), the
seed and the model version, so :func:`rerun` can show the stored answer is reproduced byte
for byte. An export is one JSON document with a format version, a checksum and this
installation's Ed25519 signature (app/signing.py); an import checks all of it first (the
signature, every time as ISO 8601 UTC, every reference) and then writes it in one
transaction. See docs/security.md. The record as the API shows it (the decision in force,
the chain's check) is :mod:`app.services.record`, re-exported here.
"""

from __future__ import annotations

import copy
import hashlib
import json
from collections.abc import Container
from dataclasses import asdict
from datetime import UTC, datetime
from importlib import metadata
from typing import Any

from app import MODEL_VERSION, __version__, jsonsafe, signing
from app.config import Settings, trusted_fingerprints
from app.errors import FieldError, PlanError, validate
from app.schemas.plan import Plan, Wind
from app.schemas.store import (
    EXPORT_FORMAT,
    EXPORT_FORMAT_VERSION,
    AssessmentIn,
    ExportDocument,
)
from app.services import assess
from app.services.ballistic import MotorLookup
from app.services.record import (
    assessment_out,
    assessment_summary,
    current_decision,
    decision_out,
    default_plan_name,
    iso_utc,
    parse_utc,
    plan_json,
    plan_out,
    plan_summary,
    record,
    require_assessment,
    require_plan,
    verify,
)
from app.store import (
    AssessmentRow,
    DecisionRow,
    ImportedPlan,
    LandingRow,
    MotorRow,
    NewAssessment,
    Store,
    canonical_json,
    now_utc,
)

# The record's functions are the service's too (the web and the CLI call service.record).
__all__ = [
    "assessment_input",
    "assessment_out",
    "assessment_summary",
    "current_decision",
    "decision_out",
    "default_plan_name",
    "export_plan",
    "import_trust",
    "iso_utc",
    "model_stamp",
    "new_assessment",
    "parse_export",
    "parse_utc",
    "plan_json",
    "plan_out",
    "plan_summary",
    "record",
    "require_assessment",
    "require_plan",
    "rerun",
    "run_input",
    "stamp_changes",
    "verify",
]


# -- stage 2 --------------------------------------------------------------------------


def assessment_input(saved_plan: dict[str, Any], day: AssessmentIn) -> Plan:
    """The saved plan with the day's wind and, if given, the launch time."""
    data = copy.deepcopy(saved_plan)
    data["wind"] = day.wind.model_dump(mode="json", exclude_none=True)
    if day.launch_time is not None:
        launch = day.launch_time
        # A time without a zone (a datetime-local field) is read as UTC, as the page says.
        if launch.tzinfo is None:
            launch = launch.replace(tzinfo=UTC)
        data["flight"]["launch_time"] = iso_utc(launch)
    return validate(Plan, data)


# The libraries whose numbers are in an answer (random draws, quadrature, geometry,
# projection, the METAR reports' sky): a new version of one can change an answer.
RUNTIME_PACKAGES = ("numpy", "scipy", "shapely", "pyproj", "metar")


def model_stamp() -> str:
    """What an answer is made by, as product tokens: ``app.MODEL_VERSION`` and the versions of
    :data:`RUNTIME_PACKAGES` (``rso-planner-model/1 numpy/2.4.6 scipy/1.17.1 ...``). Stored in
    an assessment's ``model_version``, so a re-run that differs can say which changed."""
    return " ".join([MODEL_VERSION, *(f"{n}/{metadata.version(n)}" for n in RUNTIME_PACKAGES)])


def stamp_changes(stored: str, now: str) -> list[str]:
    """What differs between two :func:`model_stamp` texts, one line per part (``numpy 2.1.3
    -> 2.4.6``); a part an old stamp did not record says so. [] when they agree."""

    def parts(stamp: str) -> dict[str, str]:
        tokens = [t.partition("/") for t in stamp.split()]
        found = {name: version for name, _slash, version in tokens}
        if tokens:  # the model's own token, whatever its name was then
            found["model"] = stamp.split()[0]
            found.pop(tokens[0][0], None)
        return found

    before, after = parts(stored), parts(now)
    return [
        f"{name} {before.get(name, '(not recorded)')} -> {after.get(name, '(not recorded)')}"
        for name in ["model", *RUNTIME_PACKAGES]
        if before.get(name) != after.get(name)
    ]


def run_input(plan: Plan, motors: MotorLookup | None = None) -> dict[str, Any]:
    """Run the assess service (``motors``: the store's uploaded .eng texts by id); the
    answer as JSON data."""
    answer = assess.run(plan, motors=motors)
    data: dict[str, Any] = json.loads(answer.model_dump_json())
    return data


def new_assessment(plan: Plan, answer: dict[str, Any]) -> NewAssessment:
    wind: Wind | None = plan.wind
    assert wind is not None
    decision = answer.get("decision")
    status = decision.get("status") if isinstance(decision, dict) else None
    return NewAssessment(
        wind=wind.model_dump(mode="json", exclude_none=True),
        wind_source=wind.source,
        valid_from=iso_utc(wind.valid_from),
        valid_to=iso_utc(wind.valid_to),
        launch_time=iso_utc(plan.flight.launch_time),
        input=plan_json(plan),
        answer=answer,
        model_status=status if isinstance(status, str) else None,
        seed=plan.simulation.seed,
        model_version=model_stamp(),
    )


def rerun(row: AssessmentRow, motors: MotorLookup | None = None) -> tuple[bool, str]:
    """Run a stored assessment's input again; whether the answer is the same bytes."""
    plan = Plan.model_validate(row.input)
    fresh = canonical_json(run_input(plan, motors))
    return fresh == row.answer_json, fresh


# -- export and import ----------------------------------------------------------------


def _checksum(body: dict[str, Any]) -> str:
    content = {k: v for k, v in body.items() if k != "checksum"}
    return hashlib.sha256(canonical_json(content).encode("utf-8")).hexdigest()


def _signed_content(body: dict[str, Any]) -> bytes:
    """What the signature covers: the canonical JSON of all but checksum and signature."""
    content = {k: v for k, v in body.items() if k not in ("checksum", "signature")}
    return canonical_json(content).encode("utf-8")


def export_plan(
    store: Store, plan_id: str, key: signing.InstallationKey | None = None
) -> dict[str, Any]:
    """One JSON document: the plan, all its assessments and decisions, the motors it uses,
    signed with this installation's key (the one beside the database unless ``key``)."""
    plan = require_plan(store, plan_id)
    assessments = store.list_assessments(plan_id)
    motor_ids = {
        m["motor_id"]
        for p in [plan.plan, *(a.input for a in assessments)]
        if isinstance(m := p.get("motor"), dict) and m.get("motor_id")
    }
    motors = [row for mid in sorted(motor_ids) if (row := store.get_motor_row(mid)) is not None]
    body: dict[str, Any] = {
        "format": EXPORT_FORMAT,
        "format_version": EXPORT_FORMAT_VERSION,
        "exported_at": now_utc(),
        "app_version": __version__,
        "plan": {
            "id": plan.id,
            "name": plan.name,
            "created_at": plan.created_at,
            "plan": plan.plan,
        },
        "assessments": [
            {
                "id": a.id,
                "created_at": a.created_at,
                "launch_time": a.launch_time,
                "wind": a.wind,
                "wind_source": a.wind_source,
                "valid_from": a.valid_from,
                "valid_to": a.valid_to,
                "seed": a.seed,
                "model_version": a.model_version,
                "model_status": a.model_status,
                "input": a.input,
                "answer": a.answer,
            }
            for a in assessments
        ],
        # The rows as they are (parse_export makes them back with DecisionRow(**d) and
        # MotorRow(**m)).
        "decisions": [asdict(d) for d in store.list_decisions(plan_id)],
        "motors": [asdict(m) for m in motors],
        # Inside the signed content and, on import, linked into the new plan's chain.
        "landings": [asdict(x) for x in store.list_landings(plan_id)],
    }
    key = key or signing.load_or_create(store.path)
    body["signature"] = key.sign(_signed_content(body))
    body["checksum"] = _checksum(body)
    return body


def import_trust(store: Store, settings: Settings) -> tuple[frozenset[str], bool]:
    """The keys an import here trusts (this installation's own and RSO_TRUSTED_KEYS) and
    whether an unknown key is accepted (RSO_ACCEPT_UNKNOWN_SIGNERS)."""
    own = signing.load_or_create(store.path).fingerprint
    return trusted_fingerprints(settings) | {own}, settings.accept_unknown_signers


def parse_export(
    raw: bytes, known: frozenset[str] = frozenset(), accept_unknown: bool = False
) -> ImportedPlan:
    """Check an export document completely; raise PlanError saying what is wrong.

    The signature must verify (else 422 on ``signature``) and come from a key in ``known``
    unless ``accept_unknown``; the plan then records who signed it and whether the key
    was known (:func:`import_trust` gives both for a store and its settings).
    """
    try:
        data = jsonsafe.loads(raw, "body")
    except PlanError as exc:
        errors = [FieldError(e.field, f"{e.message}: damaged file?") for e in exc.errors]
        raise PlanError(errors) from exc
    if not isinstance(data, dict):
        raise PlanError.single("body", "an export is a JSON object; this is not one")
    if data.get("format") != EXPORT_FORMAT:
        raise PlanError.single(
            "format", f"not an RSO Planner plan export (expected format {EXPORT_FORMAT!r})"
        )
    version = data.get("format_version")
    if version != EXPORT_FORMAT_VERSION:
        raise PlanError.single(
            "format_version",
            f"this file is export format version {version!r}; this program reads version "
            f"{EXPORT_FORMAT_VERSION} only",
        )
    if data.get("checksum") != _checksum(data):
        raise PlanError.single(
            "checksum",
            "the content does not match its checksum: the file is damaged or was edited",
        )
    try:
        signer = signing.verify(data.get("signature"), _signed_content(data), known)
    except signing.BadSignature as exc:
        raise PlanError.single("signature", f"{exc}; the file is refused") from exc
    if not signer.known and not accept_unknown:
        raise PlanError.single(
            "signature",
            f"signed by a key this installation does not know (fingerprint "
            f"{signer.fingerprint}); if it is the laptop you expect, add that fingerprint to "
            "RSO_TRUSTED_KEYS (or set RSO_ACCEPT_UNKNOWN_SIGNERS=1) and import it again",
        )
    _check_times(data)
    doc = validate(ExportDocument, data)
    _check_references(doc)
    assessments = [
        (
            a.id,
            NewAssessment(
                wind=raw_a["wind"],
                wind_source=a.wind_source,
                valid_from=a.valid_from,
                valid_to=a.valid_to,
                launch_time=a.launch_time,
                input=raw_a["input"],
                answer=raw_a["answer"],
                model_status=a.model_status,
                seed=a.seed,
                model_version=a.model_version,
                created_at=a.created_at,
            ),
        )
        for a, raw_a in zip(doc.assessments, data["assessments"], strict=True)
    ]
    return ImportedPlan(
        name=doc.plan.name,
        plan=data["plan"]["plan"],
        created_at=doc.plan.created_at,
        original_id=doc.plan.id,
        assessments=assessments,
        decisions=[DecisionRow(**d.model_dump()) for d in doc.decisions],
        motors=[MotorRow(**m.model_dump()) for m in doc.motors],
        landings=[LandingRow(**x.model_dump()) for x in doc.landings],
        signer=signer.fingerprint,
        signer_known=signer.known,
    )


def _check_times(data: dict[str, Any]) -> None:
    """Every time the record keeps is ISO 8601 UTC; the day's times are ISO 8601 with a
    zone. A time that is not a time is refused, never stored as text to sort later."""
    errors: list[FieldError] = []

    def need(value: object, where: str, utc: bool = True, optional: bool = False) -> None:
        if value is None and optional:
            return
        if utc:
            if parse_utc(value) is None:
                errors.append(FieldError(where, f"{value!r} is not an ISO 8601 UTC time"))
            return
        try:
            moment = datetime.fromisoformat(value) if isinstance(value, str) else None
        except ValueError:
            moment = None
        if moment is None or moment.tzinfo is None:
            errors.append(FieldError(where, f"{value!r} is not an ISO 8601 time with a zone"))

    need(data.get("exported_at"), "exported_at")
    plan = data.get("plan")
    if isinstance(plan, dict):
        need(plan.get("created_at"), "plan.created_at")
    for key, fields in (
        ("assessments", ("created_at",)),
        ("decisions", ("recorded_at",)),
        ("motors", ("created_at",)),
        ("landings", ("recorded_at",)),
    ):
        rows = data.get(key)
        for i, row in enumerate(rows if isinstance(rows, list) else []):
            if not isinstance(row, dict):
                continue
            for field in fields:
                need(row.get(field), f"{key}.{i}.{field}")
            if key == "assessments":
                for field in ("launch_time", "valid_from", "valid_to"):
                    need(row.get(field), f"{key}.{i}.{field}", utc=False, optional=True)
            if key == "landings":
                need(row.get("landed_at"), f"{key}.{i}.landed_at", optional=True)
    if errors:
        raise PlanError(errors)


def _check_references(doc: ExportDocument) -> None:
    errors: list[FieldError] = []
    assessment_ids = [a.id for a in doc.assessments]
    if len(set(assessment_ids)) != len(assessment_ids):
        errors.append(FieldError("assessments", "two assessments have the same id"))
    seen: set[str] = set()
    superseded: set[str] = set()
    assessment_of: dict[str, str] = {}
    first_of: dict[str, str] = {}
    for i, d in enumerate(doc.decisions):
        where = f"decisions.{i}"
        _check_owner(where, d.id, d.assessment_id, seen, assessment_ids, errors)
        if d.supersedes is not None:
            if d.supersedes not in seen:
                errors.append(
                    FieldError(
                        f"{where}.supersedes",
                        f"{d.supersedes} is not an earlier decision of this file",
                    )
                )
            elif d.supersedes in superseded:
                errors.append(
                    FieldError(f"{where}.supersedes", f"{d.supersedes} is superseded twice")
                )
            elif assessment_of.get(d.supersedes) != d.assessment_id:
                errors.append(
                    FieldError(
                        f"{where}.supersedes",
                        f"{d.supersedes} is a decision of another assessment: a decision "
                        "supersedes only one of its own assessment",
                    )
                )
            superseded.add(d.supersedes)
        elif d.assessment_id in first_of:
            errors.append(
                FieldError(
                    f"{where}.supersedes",
                    f"assessment {d.assessment_id} already has decision "
                    f"{first_of[d.assessment_id]}: a later one must supersede the one in force",
                )
            )
        else:
            first_of[d.assessment_id] = d.id
        assessment_of[d.id] = d.assessment_id
        seen.add(d.id)
    _check_landing_references(doc, assessment_ids, errors)
    motor_ids = {m.id for m in doc.motors}
    for i, a in enumerate(doc.assessments):
        motor = a.input.motor
        if motor is not None and motor.motor_id is not None and motor.motor_id not in motor_ids:
            errors.append(
                FieldError(f"assessments.{i}.input.motor.motor_id", "motor not in the file")
            )
    if errors:
        raise PlanError(errors)


def _check_owner(
    where: str,
    row_id: str,
    assessment_id: str,
    seen: Container[str],
    assessment_ids: list[str],
    errors: list[FieldError],
) -> None:
    """A decision's or a landing's id is new in the file and its assessment is in it."""
    if row_id in seen:
        errors.append(FieldError(f"{where}.id", f"{row_id} appears twice"))
    if assessment_id not in assessment_ids:
        errors.append(
            FieldError(f"{where}.assessment_id", f"no assessment {assessment_id} in file")
        )


def _check_landing_references(
    doc: ExportDocument, assessment_ids: list[str], errors: list[FieldError]
) -> None:
    """Landings: each on an assessment of the file, one chain per assessment (a first
    landing, then corrections each superseding the one before), as the store keeps them."""
    seen: dict[str, str] = {}
    superseded: set[str] = set()
    first_of: set[str] = set()
    for i, x in enumerate(doc.landings):
        where = f"landings.{i}"
        _check_owner(where, x.id, x.assessment_id, seen, assessment_ids, errors)
        if x.supersedes is None:
            if x.assessment_id in first_of:
                errors.append(
                    FieldError(
                        f"{where}.supersedes",
                        f"assessment {x.assessment_id} already has a landing: a later one "
                        "must supersede the one in force",
                    )
                )
            first_of.add(x.assessment_id)
        elif seen.get(x.supersedes) != x.assessment_id or x.supersedes in superseded:
            errors.append(
                FieldError(
                    f"{where}.supersedes",
                    f"{x.supersedes} is not an earlier landing in force of the same assessment",
                )
            )
        else:
            superseded.add(x.supersedes)
        seen[x.id] = x.assessment_id
