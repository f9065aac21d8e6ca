"""FastAPI dependencies: the settings and the runner live on ``app.state`` (built per app)."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends, Request

from app.config import Settings
from app.errors import PlanError
from app.schemas.plan import Plan
from app.services.ballistic import MotorLookup
from app.store import Store
from app.web.runner import SimulationRunner


def get_settings_dep(request: Request) -> Settings:
    settings: Settings = request.app.state.settings
    return settings


def get_runner(request: Request) -> SimulationRunner:
    runner: SimulationRunner = request.app.state.runner
    return runner


def get_store(request: Request) -> Store:
    store: Store = request.app.state.store
    return store


def motor_lookup(request: Request) -> MotorLookup | None:
    """Uploaded motors (``motor.motor_id``) come from the app's store, when it has one."""
    store = getattr(request.app.state, "store", None)
    return store.get_motor if store is not None else None


SettingsDep = Annotated[Settings, Depends(get_settings_dep)]
RunnerDep = Annotated[SimulationRunner, Depends(get_runner)]
StoreDep = Annotated[Store, Depends(get_store)]


def check_sample_cap(plan: Plan, settings: Settings) -> None:
    """The API caps Monte Carlo samples (the CLI may allow more)."""
    if plan.simulation.samples > settings.max_samples:
        raise PlanError.single(
            "simulation.samples",
            f"{plan.simulation.samples} is above this server's limit of {settings.max_samples}",
        )
