"""The ``rockets`` and ``sites`` tables: the saved parts of a data pack (not the record)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from app.store.base import StoreBase
from app.store.db import (
    new_id,
    now_utc,
)
from app.store.table import Table


@dataclass(frozen=True)
class RocketRow:
    id: str
    name: str
    rocket: dict[str, Any]
    created_at: str


@dataclass(frozen=True)
class SiteRow:
    id: str
    name: str
    site: dict[str, Any]
    features: dict[str, Any] | None
    created_at: str


ROCKETS = Table("rockets", RocketRow, json=["rocket"])
SITES = Table("sites", SiteRow, json=["site", "features"])


class Pack(StoreBase):
    """The store's rocket and site methods."""

    def add_rocket(self, name: str, rocket: dict[str, Any]) -> RocketRow:
        row = RocketRow(new_id(), name, rocket, now_utc())
        with self.writing() as conn:
            ROCKETS.write(conn, row)
        return row

    def get_rocket(self, rocket_id: str) -> RocketRow | None:
        return self._get(ROCKETS, rocket_id)

    def list_rockets(self) -> list[RocketRow]:
        return self._list(ROCKETS)

    def add_site(self, name: str, site: dict[str, Any], features: dict[str, Any] | None) -> SiteRow:
        row = SiteRow(new_id(), name, site, features, now_utc())
        with self.writing() as conn:
            SITES.write(conn, row)
        return row

    def get_site(self, site_id: str) -> SiteRow | None:
        return self._get(SITES, site_id)

    def list_sites(self) -> list[SiteRow]:
        return self._list(SITES)
