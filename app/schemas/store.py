"""Requests and answers of the saved-plan API (docs/api.md): separate in and out models.

In-models are strict and reject unknown keys like the plan; out-models describe what the
store gives back. The export document is versioned (:data:`EXPORT_FORMAT_VERSION`).
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

from app.schemas.plan import IsoDatetime, Plan, Site, StrictModel, Wind

EXPORT_FORMAT = "rso-planner/plan-export"
EXPORT_FORMAT_VERSION = 1


# -- in ----------------------------------------------------------------------------------


class SiteIn(StrictModel):
    """A saved site: the plan's ``site`` block and its ``features`` (houses, roads...)."""

    site: Site
    features: dict[str, Any] | None = Field(
        default=None, description="GeoJSON FeatureCollection of the site's features"
    )


class AssessmentIn(StrictModel):
    """Stage 2: the day's wind (and launch time) applied to a saved plan."""

    wind: Wind
    launch_time: IsoDatetime | None = None


class DecisionIn(StrictModel):
    status: Literal["go", "no_go"]
    name: str = Field(min_length=1, max_length=200, pattern=r"\S")
    role: str = Field(min_length=1, max_length=200, pattern=r"\S")
    note: str = Field(default="", max_length=10_000)
    supersedes: str | None = Field(default=None, max_length=100)


# -- out ---------------------------------------------------------------------------------


class RocketOut(BaseModel):
    id: str
    name: str
    created_at: str
    rocket: dict[str, Any]


class SiteOut(BaseModel):
    id: str
    name: str
    created_at: str
    site: dict[str, Any]
    features: dict[str, Any] | None


class PlanSummary(BaseModel):
    id: str
    name: str
    created_at: str
    imported_from: str | None
    imported_at: str | None
    assessments: int
    # Who signed the imported export (its key's fingerprint) and whether that key was known
    # here (this installation's own or in RSO_TRUSTED_KEYS); None for a plan made here.
    imported_signer: str | None = None
    imported_signer_known: bool | None = None


class PlanOut(PlanSummary):
    plan: dict[str, Any]


class AssessmentSummary(BaseModel):
    id: str
    plan_id: str
    created_at: str
    launch_time: str | None
    wind_source: str | None
    valid_from: str | None
    valid_to: str | None
    seed: int
    model_version: str
    model_status: str | None = Field(description="the model's decision: go, no_go, judgement")


class AssessmentOut(AssessmentSummary):
    wind: dict[str, Any]
    answer: dict[str, Any]


class DecisionOut(BaseModel):
    id: str
    assessment_id: str
    status: Literal["go", "no_go"]
    name: str
    role: str
    note: str
    supersedes: str | None
    recorded_at: str
    # The SHA-256 (hex) of the data pack PDF this decision signed
    # (GET /api/v1/assessments/{id}/datapack.pdf gives the same bytes); None when none was made.
    datapack_sha256: str | None = None
    superseded_by: str | None = None
    # Set when this decision's time is not after the one it supersedes (or its assessment's):
    # a clock was wrong, so the time is shown but not trusted; the record's order counts.
    time_warning: str | None = None


class RecordOut(BaseModel):
    """A plan's record in the order it was written. ``current_decision`` is the one in force:
    the head of a supersedes chain (a decision nothing supersedes), the one written last when
    several assessments have one; never chosen by its time, which a wrong clock can set."""

    plan: PlanSummary
    assessments: list[AssessmentSummary]
    decisions: list[DecisionOut]
    current_decision: DecisionOut | None


class ChainOut(BaseModel):
    """Whether a plan's hash chain holds (GET /api/v1/plans/{id}/verify)."""

    plan_id: str
    ok: bool
    links: int
    head_hash: str
    problems: list[str]
    imported_signer: str | None = None
    imported_signer_known: bool | None = None


class RerunOut(BaseModel):
    assessment_id: str
    identical: bool
    stored_model_version: str = Field(
        description="the model and library versions the stored answer was made with"
    )
    model_version: str = Field(description="the same, of this re-run")
    changed: list[str] = Field(
        description="what differs between the two (the model, numpy, scipy, shapely, pyproj, "
        "metar), one line each: the reason an answer that is not identical may differ"
    )


# -- the export document -----------------------------------------------------------------


class ExportedPlan(StrictModel):
    id: str = Field(min_length=1, max_length=100)
    name: str = Field(min_length=1, max_length=200)
    created_at: str = Field(min_length=1, max_length=40)
    plan: Plan


class ExportedAssessment(StrictModel):
    id: str = Field(min_length=1, max_length=100)
    created_at: str = Field(min_length=1, max_length=40)
    launch_time: str | None
    wind: Wind
    wind_source: str | None
    valid_from: str | None
    valid_to: str | None
    seed: int
    model_version: str
    model_status: str | None
    input: Plan
    answer: dict[str, Any]


class ExportedDecision(StrictModel):
    id: str = Field(min_length=1, max_length=100)
    assessment_id: str = Field(min_length=1, max_length=100)
    status: Literal["go", "no_go"]
    name: str = Field(min_length=1, max_length=200)
    role: str = Field(min_length=1, max_length=200)
    note: str = Field(max_length=10_000)
    supersedes: str | None
    recorded_at: str = Field(min_length=1, max_length=40)
    # Absent in exports written before the data pack digest (schema 5).
    datapack_sha256: str | None = Field(default=None, pattern=r"^[0-9a-f]{64}$")


class ExportedLanding(StrictModel):
    id: str = Field(min_length=1, max_length=100)
    assessment_id: str = Field(min_length=1, max_length=100)
    east_m: float = Field(ge=-1_000_000, le=1_000_000)
    north_m: float = Field(ge=-1_000_000, le=1_000_000)
    lat: float | None = Field(ge=-90, le=90)
    lon: float | None = Field(ge=-180, le=180)
    landed_at: str | None = Field(max_length=40)
    source: Literal["gps", "observed", "tracker"]
    note: str = Field(max_length=10_000)
    file: dict[str, Any] | None
    supersedes: str | None
    recorded_at: str = Field(min_length=1, max_length=40)


class ExportedMotor(StrictModel):
    id: str = Field(min_length=1, max_length=100)
    designation: str
    eng: str
    created_at: str


class ExportDocument(StrictModel):
    """One plan with everything it rests on. ``checksum`` is the SHA-256 of the canonical
    JSON of the document without it, so a damaged file is caught; ``signature`` is the
    exporting installation's Ed25519 signature of that JSON without checksum and signature
    (app/signing.py), so an edited file, even with its checksum recomputed, is refused."""

    format: Literal["rso-planner/plan-export"]
    format_version: Literal[1]
    exported_at: str
    app_version: str
    checksum: str
    signature: dict[str, str] | None = None
    plan: ExportedPlan
    assessments: list[ExportedAssessment]
    decisions: list[ExportedDecision]
    motors: list[ExportedMotor] = Field(default_factory=list)
    # Where the rockets landed (issue 13); an export made before landings has none.
    landings: list[ExportedLanding] = Field(default_factory=list)
