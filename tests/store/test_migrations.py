"""Forward migrations from every earlier schema version, on real files."""

from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from app import store as store_module
from app.store import MIGRATIONS, Store, StoreError, connect, migrate, schema_version

LATEST = len(MIGRATIONS)


def _schema(path: Path) -> list[tuple[str, str, str]]:
    conn = sqlite3.connect(path)
    rows = conn.execute(
        "SELECT type, name, sql FROM sqlite_master WHERE name NOT LIKE 'sqlite_%' ORDER BY name"
    ).fetchall()
    conn.close()
    return [(t, n, " ".join((s or "").split())) for t, n, s in rows]


def _old_database(path: Path, version: int) -> None:
    """A file as a program of schema ``version`` left it, with a row in what existed."""
    conn = connect(path)
    migrate(conn, target=version)
    if version >= 1:
        conn.execute(
            "INSERT INTO motors VALUES ('m1', 'K400', 'K400 54 400 0 1 2 X\n0.1 10\n1 0\n', 't0')"
        )
    conn.close()


def test_there_is_more_than_one_version() -> None:
    # Otherwise "from every earlier version" would test nothing.
    assert LATEST >= 2


@pytest.mark.parametrize("version", range(LATEST))
def test_migrates_from_every_earlier_version(tmp_path: Path, version: int) -> None:
    old = tmp_path / f"v{version}.sqlite3"
    _old_database(old, version)
    assert schema_version(sqlite3.connect(old)) == version

    store = Store.open(old)

    assert schema_version(sqlite3.connect(old)) == LATEST
    fresh = tmp_path / "fresh.sqlite3"
    Store.open(fresh)
    assert _schema(old) == _schema(fresh)
    if version >= 1:
        assert store.get_motor("m1") == "K400 54 400 0 1 2 X\n0.1 10\n1 0\n"
    # The migrated file takes the newest writes.
    plan = store.add_plan("after migration", {"rocket": {}, "flight": {}})
    assert store.get_plan(plan.id) is not None


def test_opening_twice_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "db.sqlite3"
    Store.open(path)
    before = _schema(path)
    Store.open(path)
    assert _schema(path) == before


def test_a_newer_database_is_refused_not_downgraded(tmp_path: Path) -> None:
    path = tmp_path / "future.sqlite3"
    Store.open(path)
    conn = sqlite3.connect(path)
    conn.execute(f"PRAGMA user_version = {LATEST + 1}")
    conn.close()
    with pytest.raises(StoreError, match="newer than this program"):
        Store.open(path)
    assert schema_version(sqlite3.connect(path)) == LATEST + 1


def test_a_failing_step_leaves_the_previous_version_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "db.sqlite3"
    Store.open(path)
    broken = [*MIGRATIONS, ("CREATE TABLE half_done (x INTEGER)", "THIS IS NOT SQL")]
    monkeypatch.setattr(store_module, "MIGRATIONS", broken)
    with pytest.raises(sqlite3.OperationalError):
        Store.open(path)
    monkeypatch.undo()
    assert schema_version(sqlite3.connect(path)) == LATEST
    assert "half_done" not in {name for _, name, _ in _schema(path)}
