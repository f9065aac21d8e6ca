"""Typed errors the physics raises on input it cannot work with."""

from __future__ import annotations


class ModelInputError(ValueError):
    """An argument of a physics function is out of its domain.

    ``name`` is the argument (or a dotted path inside it) so that the caller can map it to
    the field the user typed.
    """

    def __init__(self, name: str, message: str) -> None:
        self.name = name
        self.message = message
        super().__init__(f"{name}: {message}")
