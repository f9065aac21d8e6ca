"""Pydantic models of the API contract (../shared/spec/API.md): the plan in, the answers out."""
