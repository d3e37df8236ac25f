"""A TOML table being read: typed getters and unknown keys named with their file and key.

Shared by the scenario (:mod:`hvsumo.scenario`), its site (:mod:`hvsumo.site_inputs`) and the
study files (:mod:`hvsumo.studies.study`): every error is one line naming the file, the key and
what was expected (:class:`~hvsumo.errors.InputError`).
"""

from __future__ import annotations

import math
from typing import Any

from hvsumo.errors import InputError, near_match


def array_of_tables(value, key: str, source: str) -> list:
    """*value* of ``[[key]]``: a list (of tables), else an error naming *key*."""
    if not isinstance(value, list):
        raise InputError(f"{key}: expected [[{key}]] tables", source)
    return value


class TomlTable:
    """A TOML table being read: typed getters that name file and key, and a check for unknowns.

    With *keys* (every key the table may hold) an unknown key is reported at once, before any
    missing or wrong value, so that a typo is named as the typo
    (``scenario.durration_s: unknown key (did you mean 'duration_s'?)``), not as the key it
    misses.
    """

    def __init__(self, data: dict, where: str, source: str, keys: set[str] | None = None):
        if not isinstance(data, dict):
            raise InputError(f"[{where}]: expected a table, got {type(data).__name__}", source)
        self.data, self.where, self.source, self.used = data, where, source, set()
        if keys is not None:
            self.finish(keys)

    def _err(self, key: str, message: str) -> InputError:
        return InputError(f"{self.where}.{key}: {message}", self.source)

    def get(self, key: str, kind: type | tuple, default: Any = ..., check=None, expect=""):
        self.used.add(key)
        if key not in self.data:
            if default is ...:
                typo = [k for k in self.data if k not in self.used and near_match(k, [key])]
                if typo:
                    raise self._err(typo[0], f"unknown key{near_match(typo[0], [key])}")
                raise self._err(key, f"missing; expected {expect or _kind_name(kind)}")
            return default
        value = self.data[key]
        kinds = kind if isinstance(kind, tuple) else (kind,)
        ok = isinstance(value, kinds) and not (isinstance(value, bool) and bool not in kinds)
        if float in kinds and isinstance(value, int) and not isinstance(value, bool):
            ok, value = True, value if int in kinds else float(value)
        if not ok:
            raise self._err(key, f"expected {expect or _kind_name(kind)}, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise self._err(key, f"expected a finite number, got {value!r}")
        if check is not None and not check(value):
            raise self._err(key, f"expected {expect}, got {value!r}")
        return value

    def finish(self, allowed: set[str] | None = None):
        allowed = self.used if allowed is None else allowed | self.used
        for key in self.data:
            if key not in allowed:
                raise self._err(key, f"unknown key{near_match(key, allowed)}")


def _kind_name(kind) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    names = {str: "a string", int: "an integer", float: "a number", bool: "true or false",
             dict: "a table", list: "an array"}
    return " or ".join(names.get(k, k.__name__) for k in kinds)
