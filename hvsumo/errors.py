"""The one error type of hvsumo's inputs.

Every problem with a user's file or value is raised as :class:`InputError` with a one-line message
that names the file, the key (or line) and what was expected. The CLI prints that line and exits
with status 2; the Python API lets it propagate.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class InputError(ValueError):
    """A scenario, study, profile or truck value that cannot be used.

    Parameters
    ----------
    message : str
        What was wrong and what was expected.
    source : str, optional
        The file (and key or line) the value came from; prefixed as ``source: message``.
    """

    def __init__(self, message: str, source: str | None = None):
        self.source = source
        self.detail = message
        super().__init__(f"{source}: {message}" if source else message)


class SimulationError(RuntimeError):
    """SUMO refused the network or demand; the message is SUMO's own, on one line."""


def near_match(word: str, choices: Iterable[str]) -> str:
    """Return ``" (did you mean 'x'?)"`` for the closest of *choices*, or ``""``."""
    close = difflib.get_close_matches(word, list(choices), n=1)
    return f" (did you mean '{close[0]}'?)" if close else ""


def describe(err: BaseException) -> str:
    """An exception on one line: ``Type: first line of its message`` (or just ``Type``)."""
    text = str(err).strip().splitlines()
    return f"{type(err).__name__}: {text[0]}" if text else type(err).__name__


def require_columns(df, columns: Iterable[str], what: str, *, allow_empty: bool = True) -> None:
    """Raise :class:`InputError` unless *df* is a DataFrame with every one of *columns* (and,
    unless *allow_empty*, a row); the message starts with *what* and lists the columns it has."""
    import pandas as pd

    if not isinstance(df, pd.DataFrame):
        raise InputError(f"{what}: expected a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise InputError(f"{what}: missing column(s) {', '.join(missing)}; "
                         f"have {', '.join(map(str, df.columns)) or 'none'}")
    if df.empty and not allow_empty:
        raise InputError(f"{what}: the table has no rows")
