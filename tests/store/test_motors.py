"""Uploaded motors survive in the real SQLite file and come back byte for byte."""

from __future__ import annotations

from pathlib import Path

from app.store import Store

ENG = """; a test motor written for these tests
K400 54 400 0 1.2 2.5 TEST
0.1 500
2.0 400
3.0 0
"""


def test_motor_round_trip_across_reopen(tmp_path: Path) -> None:
    path = tmp_path / "rso.sqlite3"
    motor_id = Store.open(path).add_motor("K400", ENG)
    again = Store.open(path)
    assert again.get_motor(motor_id) == ENG
    row = again.get_motor_row(motor_id)
    assert row is not None and row.designation == "K400"


def test_unknown_motor_is_none(tmp_path: Path) -> None:
    store = Store.open(tmp_path / "rso.sqlite3")
    assert store.get_motor("no-such-id") is None


def test_database_is_in_wal_mode_with_a_version(tmp_path: Path) -> None:
    import sqlite3

    from app.store import MIGRATIONS

    path = tmp_path / "rso.sqlite3"
    Store.open(path)
    conn = sqlite3.connect(path)
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert conn.execute("PRAGMA user_version").fetchone()[0] == len(MIGRATIONS)
