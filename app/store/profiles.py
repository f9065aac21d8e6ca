"""The ``error_profiles`` table: named error-model factors fitted from recorded landings
(a record table: a profile never changes, a new fit gets a new name)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from app.store.base import StoreBase
from app.store.db import Conflict, new_id, now_utc
from app.store.table import Table


@dataclass(frozen=True)
class ErrorProfileRow:
    """A named set of error-model factors (fitted from recorded landings)."""

    id: str
    name: str
    k_random: float
    k_variability: float
    correlation_length_m: float
    fit: dict[str, Any]
    created_at: str


TABLE = Table("error_profiles", ErrorProfileRow, json=["fit"])


class Profiles(StoreBase):
    """The store's error-profile methods."""

    def add_error_profile(
        self,
        name: str,
        k_random: float,
        k_variability: float,
        correlation_length_m: float,
        fit: dict[str, Any],
    ) -> ErrorProfileRow:
        """Save a named profile; Conflict when the name is taken (profiles never change)."""
        row = ErrorProfileRow(
            new_id(), name, k_random, k_variability, correlation_length_m, fit, now_utc()
        )
        with self.writing() as conn:
            if conn.execute("SELECT 1 FROM error_profiles WHERE name = ?", (name,)).fetchone():
                raise Conflict(f"an error profile named {name!r} exists: profiles never change")
            TABLE.write(conn, row)
        return row

    def get_error_profile(self, name: str) -> ErrorProfileRow | None:
        return self._get(TABLE, name, "name")

    def list_error_profiles(self) -> list[ErrorProfileRow]:
        return self._list(TABLE, "rowid")
