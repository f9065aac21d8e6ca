"""The store names its columns in every SELECT and maps each table's rows in one place
(issue 17, point 4): a column that a later migration adds is never read by a code path
that does not know it, so adding one breaks no read."""

from __future__ import annotations

import ast
import sqlite3
from pathlib import Path
from typing import Any

from app.store import (
    LandingRow,
    Store,
    assessments,
    decisions,
    jobs,
    landings,
    motors,
    pack,
    plans,
    profiles,
)
from tests.store.conftest import fake_assessment

STORE = Path(__file__).resolve().parents[2] / "app" / "store"

ENG = "; test motor\nK400 54 400 0 1.2 2.5 TEST\n0.1 500\n2.0 400\n3.0 0\n"


def _fill(store: Store, small_plan: dict[str, Any]) -> tuple[str, str]:
    """One row in every table; the plan's and the job's ids."""
    store.add_motor("K400", ENG)
    store.add_rocket("r", {"name": "r"})
    store.add_site("s", {"name": "s"}, {"features": []})
    plan = store.add_plan("p", small_plan)
    a = fake_assessment(store, plan.id)
    store.add_decision(a.id, "go", "A. RSO", "RSO", "fine", datapack_sha256="0" * 64)
    store.add_landing(
        LandingRow("", a.id, 1.0, 2.0, None, None, None, "observed", "", None, None, "")
    )
    store.add_error_profile("club", 1.0, 1.0, 100.0, {"n": 1})
    job = store.add_job("season", {"x": 1}, {"plan_sha256": "a", "archive_sha256": "b"}, 3)
    return plan.id, job.id


def _read(store: Store, plan_id: str, job_id: str) -> dict[str, object]:
    """Everything the store reads back of those rows."""
    return {
        "motors": store.list_motors(),
        "rockets": store.list_rockets(),
        "sites": store.list_sites(),
        "plans": store.list_plans(),
        "plan": store.get_plan(plan_id),
        "assessments": store.list_assessments(plan_id),
        "latest": store.latest_assessment(plan_id),
        "decisions": store.list_decisions(plan_id),
        "landings": store.list_landings(plan_id),
        "in_force": store.landings_in_force(),
        "profiles": store.list_error_profiles(),
        "job": store.get_job(job_id),
    }


def test_a_column_added_later_breaks_no_read(tmp_path: Path, small_plan: dict[str, Any]) -> None:
    store = Store.open(tmp_path / "db.sqlite3")
    plan_id, job_id = _fill(store, small_plan)
    before = _read(store, plan_id, job_id)
    assert all(before.values()), before
    conn = sqlite3.connect(store.path)
    tables = [
        name
        for (name,) in conn.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'"
        )
    ]
    assert {"motors", "plans", "assessments", "decisions", "landings", "jobs"} <= set(tables)
    for table in tables:
        conn.execute(f"ALTER TABLE {table} ADD COLUMN added_later TEXT DEFAULT 'new'")
    conn.commit()
    conn.close()
    after = _read(Store.open(store.path), plan_id, job_id)
    for key, value in before.items():
        assert after[key] == value, key


def test_no_select_star_outside_the_chain_hash() -> None:
    """``SELECT *`` (or ``x.*``) is only in chain.row_content, which hashes the whole row."""
    found = []
    for path in sorted(STORE.glob("*.py")):
        tree = ast.parse(path.read_text())
        docstrings = {
            id(node.value)
            for node in ast.walk(tree)
            if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
        }
        for node in ast.walk(tree):
            if id(node) in docstrings:
                continue
            if isinstance(node, ast.Constant) and isinstance(node.value, str):
                text = " ".join(node.value.split()).upper()
                if "SELECT *" in text or ".* FROM" in text or ".*," in text:
                    found.append(f"{path.name}:{node.lineno}")
    assert found == ["chain.py:55"], found


def test_each_table_has_one_mapper_and_its_inserts_name_every_column() -> None:
    """Every table module maps rows in its one ``Table`` (``TABLE``, or one per table) and
    writes the columns it reads: the SELECT and the INSERT name the same list."""
    tables = [m.TABLE for m in (assessments, decisions, jobs, landings, motors, plans, profiles)]
    for table in [*tables, pack.ROCKETS, pack.SITES]:
        assert callable(table.from_row) and callable(table.to_params)
        assert table.insert.count("?") == len(table.columns), table.name
        assert table.select() == f"SELECT {', '.join(table.columns)} FROM {table.name}"
