"""A campaign's results: a Parquet dataset, one row per run, written batch by batch.

The dataset is a directory of ``part-*.parquet`` files. Each batch of finished runs is
written as a new file under a temporary name (``.part-*.tmp``), synced, then renamed:
a crash leaves every stored file whole (at worst a stray temporary file, which readers
ignore). Rows are identified by their ``run_id`` (the run's parameters as JSON); a run
stored twice (an error retried by ``--resume``) counts with its latest row.
"""

from __future__ import annotations

import json
import os
import time
import uuid
from pathlib import Path

from drake_nav.errors import InputError


def read_rows(path, field: str = "") -> list[dict]:
    """Every run stored at ``path`` (a dataset directory or one Parquet file), the
    latest row of each ``run_id``, in the order they were stored."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    path = Path(path)
    if not path.exists():
        raise InputError("no such file or directory", source=str(path), field=field)
    files = _parts(path) if path.is_dir() else [path]
    if not files:
        raise InputError("holds no Parquet results (part-*.parquet)", source=str(path),
                         field=field)
    tables = []
    for file in files:
        try:
            tables.append(pq.read_table(file))
        except (pa.ArrowException, OSError):
            raise InputError("not a Parquet file", source=str(file), field=field) from None
    rows = pa.concat_tables(tables, promote_options="permissive").to_pylist()
    latest = {row.get("run_id", k): row for k, row in enumerate(rows)}
    return list(latest.values())


class ResultStore:
    """The dataset at ``path`` (``--results``): ``resume`` continues the campaign stored
    there; without it the path must hold no results yet."""

    def __init__(self, path, resume: bool = False):
        self.path = Path(path)
        if self.path.exists() and not self.path.is_dir():
            raise InputError(f"{self.path} is a file, not a Parquet dataset (a directory)",
                             field="--results")
        if not resume and self.path.is_dir() and _parts(self.path):
            raise InputError(f"{self.path} already holds results: --resume continues that "
                             "campaign, or choose another path", field="--results")
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise InputError(f"cannot create {self.path} ({error.strerror})",
                             field="--results") from None

    def finished(self) -> dict[str, dict]:
        """run_id -> stored row, for the runs that finished without an error (those
        that raised are run again)."""
        if not _parts(self.path):
            return {}
        return {row["run_id"]: row for row in read_rows(self.path, "--results")
                if row.get("error") is None and row.get("run_id") is not None}

    def write(self, rows: list[dict]) -> Path | None:
        """Stores ``rows`` as one new file of the dataset, atomically."""
        if not rows:
            return None
        import pyarrow.parquet as pq

        name = f"part-{time.time_ns():020d}-{os.getpid()}-{uuid.uuid4().hex[:8]}.parquet"
        temporary = self.path / f".{name}.tmp"
        try:
            with open(temporary, "wb") as out:
                pq.write_table(_table(rows), out)
                out.flush()
                os.fsync(out.fileno())
            os.replace(temporary, self.path / name)
        finally:
            temporary.unlink(missing_ok=True)
        return self.path / name


class BatchWriter:
    """Buffers finished rows and stores them as a batch every ``seconds`` or ``rows``
    rows (and on :meth:`flush`): a stopped campaign loses only the runs in flight."""

    def __init__(self, store: ResultStore | None, seconds: float = 5.0, rows: int = 32):
        self.store, self.seconds, self.rows = store, seconds, rows
        self.buffer: list[dict] = []
        self.last = time.monotonic()

    def add(self, row: dict) -> None:
        self.buffer.append(row)
        if len(self.buffer) >= self.rows or time.monotonic() - self.last >= self.seconds:
            self.flush()

    def flush(self) -> None:
        if self.store is not None and self.buffer:
            self.store.write(self.buffer)
        self.buffer = []
        self.last = time.monotonic()


def _parts(directory: Path) -> list[Path]:
    return sorted(directory.glob("part-*.parquet"))


def _table(rows: list[dict]):
    """The rows as an Arrow table: the union of their keys, missing values null; a
    column whose values Arrow cannot type together (e.g. lists and numbers) as JSON."""
    import pyarrow as pa

    columns = list(dict.fromkeys(key for row in rows for key in row))
    arrays = {}
    for key in columns:
        values = [row.get(key) for row in rows]
        try:
            arrays[key] = pa.array(values)
        except (pa.ArrowException, TypeError, ValueError):
            arrays[key] = pa.array([None if v is None else json.dumps(v, default=str)
                                    for v in values])
    return pa.table(arrays)
