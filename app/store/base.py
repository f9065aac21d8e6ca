"""The connections every table's methods use: one per operation, reads in one snapshot,
writes in one ``BEGIN IMMEDIATE`` transaction.

Why: FastAPI runs sync routes in threads; a connection is cheap and never shared between
threads, each with foreign keys on and a busy timeout, so two writers wait for each other
instead of failing. WAL mode with ``synchronous=FULL``: a committed write survives a power
cut, readers never block the writer, and a crash in the middle of a write leaves the last
committed state. Every write is one transaction: all of it lands or none of it does.
"""

from __future__ import annotations

import sqlite3
from collections.abc import Callable, Iterator, Sequence
from contextlib import closing, contextmanager
from pathlib import Path
from typing import Any, TypeVar

from app.store.db import connect
from app.store.table import Table

T = TypeVar("T")


class StoreBase:
    """The path and the connections; :class:`app.store.Store` adds the tables' methods."""

    def __init__(self, path: Path) -> None:
        self.path = path
        # What Store.open found wrong with the guards and put back (restore_guards=True).
        self.restored_guards: list[str] = []

    @contextmanager
    def reading(self) -> Iterator[sqlite3.Connection]:
        """A connection for reads; a multi-statement read sees one snapshot."""
        with closing(connect(self.path)) as conn:
            conn.execute("BEGIN")
            yield conn
            conn.execute("COMMIT")

    @contextmanager
    def writing(self) -> Iterator[sqlite3.Connection]:
        """One write transaction: committed if the block ends, rolled back if it raises."""
        with closing(connect(self.path)) as conn:
            # IMMEDIATE takes the write lock now, so two writers queue (busy timeout)
            # instead of one failing half-way with "database is locked".
            conn.execute("BEGIN IMMEDIATE")
            try:
                yield conn
            except BaseException:
                conn.execute("ROLLBACK")
                raise
            conn.execute("COMMIT")

    def _one(self, sql: str, params: Sequence[Any], make: Callable[[sqlite3.Row], T]) -> T | None:
        """The one row a read finds, made into ``make(row)``; None when it finds none."""
        with self.reading() as conn:
            row = conn.execute(sql, params).fetchone()
        return None if row is None else make(row)

    def _all(self, sql: str, params: Sequence[Any], make: Callable[[sqlite3.Row], T]) -> list[T]:
        """Every row a read finds, each made into ``make(row)``."""
        with self.reading() as conn:
            rows = conn.execute(sql, params).fetchall()
        return [make(r) for r in rows]

    def _get(self, table: Table[T], value: str, column: str = "id") -> T | None:
        """The row of ``table`` whose ``column`` is ``value``; None when there is none."""
        return self._one(f"{table.select()} WHERE {column} = ?", (value,), table.from_row)

    def _list(self, table: Table[T], order: str = "created_at, rowid") -> list[T]:
        """Every row of ``table``, in ``order``."""
        return self._all(f"{table.select()} ORDER BY {order}", (), table.from_row)
