"""Plain value classes that behave as dataclasses do (comparison, repr, and hash for
the frozen ones) without being built at import: a dataclass costs start-up time
(its methods are generated and compiled when its module is imported), and the
classes here are made on every command.

A subclass names its fields, in order, in `FIELDS` (and, for one without a
__dict__, in __slots__) and writes its own __init__. Equality and repr are the
dataclass's: same class and equal fields in order; `Name(field=value, ...)`
(tests/test_record.py holds each against the dataclass it replaces).
`dataclasses.replace` does not work on them: a class that is copied with changes
stays a dataclass.
"""

from __future__ import annotations

from typing import Any, ClassVar


class Record:
    """eq and repr over FIELDS; unhashable, as a dataclass with eq and not frozen."""

    __slots__ = ()
    FIELDS: ClassVar[tuple[str, ...]] = ()

    def _values(self) -> tuple[Any, ...]:
        return tuple(getattr(self, name) for name in self.FIELDS)

    def __eq__(self, other: object) -> bool:
        if other.__class__ is self.__class__:
            return self._values() == other._values()  # type: ignore[attr-defined]
        return NotImplemented

    def __repr__(self) -> str:
        inner = ", ".join(f"{name}={getattr(self, name)!r}" for name in self.FIELDS)
        return f"{self.__class__.__qualname__}({inner})"


class FrozenRecord(Record):
    """A Record hashed by its fields, as a frozen dataclass is (its fields are not
    reassigned: by convention, not enforced)."""

    __slots__ = ()

    def __hash__(self) -> int:
        return hash(self._values())
