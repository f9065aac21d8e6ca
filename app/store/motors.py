"""The ``motors`` table: uploaded RASP .eng texts (a record table: append-only)."""

from __future__ import annotations

import sqlite3
from collections.abc import Sequence
from dataclasses import dataclass

from app.store.base import StoreBase
from app.store.db import new_id, now_utc
from app.store.table import Table


@dataclass(frozen=True)
class MotorRow:
    id: str
    designation: str
    eng: str
    created_at: str


TABLE = Table("motors", MotorRow)


class Motors(StoreBase):
    """The store's motor methods."""

    def add_motor(self, designation: str, eng_text: str) -> str:
        """Save an uploaded motor (its RASP .eng text); return its id."""
        row = MotorRow(new_id(), designation, eng_text, now_utc())
        with self.writing() as conn:
            self._insert_motor(conn, row)
        return row.id

    @staticmethod
    def _insert_motor(conn: sqlite3.Connection, row: MotorRow) -> None:
        TABLE.write(conn, row)

    def get_motor(self, motor_id: str) -> str | None:
        """The .eng text of a saved motor, or None when the id names nothing."""
        return self._one("SELECT eng FROM motors WHERE id = ?", (motor_id,), lambda r: str(r[0]))

    def get_motor_row(self, motor_id: str) -> MotorRow | None:
        return self._get(TABLE, motor_id)

    def list_motors(self) -> Sequence[MotorRow]:
        return self._list(TABLE)
