"""Outputs that appear whole or not at all."""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

from hvsumo.errors import InputError

#: Prefix of hvsumo's keys in a Parquet file's key-value (schema) metadata.
PARQUET_METADATA_PREFIX = "hvsumo."


def metadata_comment_lines(metadata: dict) -> str:
    """*metadata* as the leading comment lines of a CSV output: ``# key: <value as JSON>``."""
    return "".join(f"# {k}: {json.dumps(v, ensure_ascii=False)}\n" for k, v in metadata.items())


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside *path*; on success rename it to *path*, else delete it.

    The temporary name keeps *path*'s suffix (``.tmp-XXXX.png``) so writers that pick a format by
    extension still work. Readers never see a half-written file. The file gets the permissions
    of a normally created one (0666 less the umask), not mkstemp's 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=f".tmp{path.suffix}",
                               dir=path.parent)
    os.close(fd)
    tmp = Path(tmp)
    tmp.chmod(0o666 & ~_umask())
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path: str | Path, data: dict) -> Path:
    """Write *data* as indented JSON to *path*, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, default=str) + "\n")
    return Path(path)


def write_table(path: str | Path, df, metadata: dict[str, str] | None = None) -> Path:
    """Write a DataFrame to *path* (.parquet or .csv by extension), atomically.

    *metadata* (the run's seed, scenario, versions) goes into the Parquet schema as
    ``hvsumo.<key>``, or into leading CSV comment lines ``# key: <json>`` (read the table back with
    ``pandas.read_csv(path, comment="#")``), as for the traces.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    metadata = metadata or {}
    with atomic_path(path) as tmp:
        if path.suffix == ".parquet":
            table = pa.Table.from_pandas(df, preserve_index=False)
            extra = {f"{PARQUET_METADATA_PREFIX}{k}".encode(): str(v).encode()
                     for k, v in metadata.items()}
            schema = {**(table.schema.metadata or {}), **extra}
            pq.write_table(table.replace_schema_metadata(schema), tmp)
        else:
            with tmp.open("w", newline="") as out:
                out.write(metadata_comment_lines(metadata))
                df.to_csv(out, index=False)
    return path


def check_writable(folder: str | Path) -> None:
    """Raise InputError unless *folder* can be made and written."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        probe = folder / ".hvsumo-write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise InputError(f"output folder cannot be written: {err.strerror}", str(folder)) from None


def _umask() -> int:
    """The process's umask, read without changing it (os.umask would, for all threads)."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return 0o022
