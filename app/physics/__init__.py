"""The numeric core: numpy only, SI units, no web, no database.

A lint contract (tests/test_architecture.py) checks that nothing here imports fastapi,
pydantic, sqlite3, plotly, jinja2 or httpx.
"""
