"""The ``plans`` table: stage-1 plans, made here or imported (a record table, chained)."""

from __future__ import annotations

import sqlite3
from dataclasses import dataclass
from typing import Any

from app.store.base import StoreBase
from app.store.chain import append_link
from app.store.db import column_list, new_id, now_utc
from app.store.table import Table


@dataclass(frozen=True)
class PlanRow:
    id: str
    name: str
    plan: dict[str, Any]
    created_at: str
    imported_from: str | None
    imported_at: str | None
    assessment_count: int = 0
    imported_signer: str | None = None
    imported_signer_known: bool | None = None


TABLE = Table(
    "plans", PlanRow, json=["plan"], flags=["imported_signer_known"], computed=["assessment_count"]
)
# Every plan read also counts its assessments (the list page shows it).
SELECT = (
    f"SELECT {column_list(TABLE.columns, 'p')}, (SELECT count(*) FROM assessments a"
    " WHERE a.plan_id = p.id) AS assessment_count FROM plans p"
)


class Plans(StoreBase):
    """The store's plan methods."""

    def add_plan(self, name: str, plan: dict[str, Any]) -> PlanRow:
        row = PlanRow(new_id(), name, plan, now_utc(), None, None)
        with self.writing() as conn:
            self._insert_plan(conn, row)
        return row

    @staticmethod
    def _insert_plan(conn: sqlite3.Connection, row: PlanRow) -> None:
        """Write the plan and link it as the first row of its own chain."""
        TABLE.write(conn, row)
        append_link(conn, row.id, "plans", row.id)

    def get_plan(self, plan_id: str) -> PlanRow | None:
        return self._one(SELECT + " WHERE p.id = ?", (plan_id,), TABLE.from_row)

    def list_plans(self) -> list[PlanRow]:
        return self._all(SELECT + " ORDER BY p.created_at, p.rowid", (), TABLE.from_row)
