"""What decisions and landings share: one chain per assessment, each row superseding the
one before it, the row in force being the chain's head (never "the latest time").

The triggers of :mod:`app.store.migrations` refuse a fork, a second first row and a link to
another assessment's row; these reads let the writers say why in words the RSO can act on.
"""

from __future__ import annotations

import sqlite3
from typing import Any

from app.store.db import Conflict
from app.store.table import Table

# The tables whose rows supersede one another (their key column is ``id``, their link
# ``supersedes``, their owner ``assessment_id``).
SUCCESSIVE_TABLES = frozenset({"decisions", "landings"})


def _table(table: str) -> str:
    if table not in SUCCESSIVE_TABLES:
        raise ValueError(f"{table} rows do not supersede one another")
    return table


def head(conn: sqlite3.Connection, table: str, assessment_id: str) -> str | None:
    """The id of the assessment's row in force (no row supersedes it), or None."""
    found = conn.execute(
        f"SELECT r.id FROM {_table(table)} r WHERE r.assessment_id = ? AND NOT EXISTS"
        f" (SELECT 1 FROM {table} s WHERE s.supersedes = r.id) ORDER BY r.rowid DESC LIMIT 1",
        (assessment_id,),
    ).fetchone()
    return None if found is None else str(found["id"])


def superseded_by(conn: sqlite3.Connection, table: str, row_id: str) -> str | None:
    """The id of the row that supersedes ``row_id``, or None while it is in force."""
    later = conn.execute(
        f"SELECT id FROM {_table(table)} WHERE supersedes = ?", (row_id,)
    ).fetchone()
    return None if later is None else str(later["id"])


def refuse_a_second_head(
    conn: sqlite3.Connection, table: str, assessment_id: str, newcomer: str
) -> None:
    """Conflict when the assessment has a row in force and a new row supersedes nothing
    (``newcomer``: what the new row is called in the message)."""
    in_force = head(conn, table, assessment_id)
    if in_force is not None:
        raise Conflict(
            f"this assessment has {table[:-1]} {in_force} in force: {newcomer} names "
            "it in supersedes"
        )


def refuse_a_fork(conn: sqlite3.Connection, table: str, supersedes: str) -> None:
    """Conflict when the row ``supersedes`` names is superseded already."""
    later = superseded_by(conn, table, supersedes)
    if later is not None:
        raise Conflict(
            f"{table[:-1]} {supersedes} is already superseded by {later}; "
            "supersede that one instead"
        )


def plan_rows_sql(table: Table[Any]) -> str:
    """A plan's rows of ``table`` (the parameter: the plan's id) in the order they were
    written: their places in the plan's chain."""
    return (
        f"{table.select('r')} JOIN assessments a ON a.id = r.assessment_id"
        f" LEFT JOIN record_chain c ON c.record_table = '{_table(table.name)}'"
        " AND c.record_id = r.id WHERE a.plan_id = ? ORDER BY c.seq, r.rowid"
    )


def in_force_sql(table: str, columns: str) -> str:
    """Every assessment's row in force, over all plans, in the order they were written."""
    return (
        f"SELECT {columns} FROM {_table(table)} r WHERE NOT EXISTS"
        f" (SELECT 1 FROM {table} s WHERE s.supersedes = r.id) ORDER BY r.rowid"
    )
