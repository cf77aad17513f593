"""Checks of the options the entry points take — the CLI's flags and the Python API's
keyword arguments alike — as typed :class:`~drake_nav.errors.InputError`\\ s, and the
files they write.

Each ``check_*`` function returns the value it accepts and raises an InputError naming
the option (``field``) otherwise; :func:`argument` turns one into an ``argparse`` type,
so that the command line rejects a bad value before any work starts. Output files are
checked before the run (:func:`check_output_file`, :func:`check_output_dir`) and
written atomically (:func:`write_text_atomically`): a reader never sees half a file,
and a failed write leaves the previous file as it was.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

from drake_nav.errors import InputError
from drake_nav.scenario import MAX_TIME_LIMIT


def check_seconds(value, field: str = "time_limit", at_most: float = MAX_TIME_LIMIT):
    """A duration (s): a finite number in (0, ``at_most``]; None passes (the default)."""
    if value is None:
        return None
    if not _is_number(value) or not 0 < value <= at_most:
        raise InputError(f"must be positive (at most {at_most:g} s), got {value!r}",
                         field=field)
    return float(value)


def check_nonnegative(value, field: str) -> float:
    """A finite number ≥ 0 (e.g. a rate or a period where 0 means "as fast as possible")."""
    if not _is_number(value) or value < 0:
        raise InputError(f"must be a finite number >= 0, got {value!r}", field=field)
    return float(value)


def check_count(value, field: str = "count", minimum: int = 1) -> int:
    """An integer ≥ ``minimum`` (a count, or with ``minimum=0`` a seed)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise InputError(f"must be an integer, got {value!r}", field=field)
    if value < minimum:
        bound = "not be negative" if minimum == 0 else f"be at least {minimum}"
        raise InputError(f"must {bound}, got {value!r}", field=field)
    return int(value)


def check_seed(value, field: str = "seed") -> int:
    """A seed: an integer ≥ 0."""
    return check_count(value, field, minimum=0)


def check_choice(value, choices, field: str):
    """One of ``choices``."""
    if value not in choices:
        raise InputError(f"unknown {field.lstrip('-')} {value!r} (choose from "
                         f"{', '.join(map(str, choices))})", field=field)
    return value


#: The URL schemes LCM understands (a bad one only prints an error inside LCM).
LCM_PROVIDERS = ("udpm", "mpudpm", "memq", "tcpq", "file")


def check_lcm_url(url, field: str = "--lcm-url") -> str:
    """An LCM URL: ``""`` (LCM's default) or ``PROVIDER://...`` of LCM_PROVIDERS."""
    if not isinstance(url, str):
        raise InputError(f"expected a string, got {url!r}", field=field)
    provider = url.partition("://")[0]
    if url and provider not in LCM_PROVIDERS:
        raise InputError(f"unknown LCM provider {provider!r} in {url!r} (expected "
                         f"{', '.join(p + '://...' for p in LCM_PROVIDERS)})", field=field)
    return url


def check_output_file(path, field: str = "--json") -> Path:
    """A file that can be written: not a directory, in a directory that exists and is
    writable, or that can be created."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{path} is a directory, not a file", field=field)
    _check_creatable(path.parent, field, f"cannot write {path}")
    if path.exists() and not os.access(path, os.W_OK):
        raise InputError(f"cannot write {path}: permission denied", field=field)
    return path


def check_output_dir(path, field: str = "--plots") -> Path:
    """A directory that exists and is writable, or that can be created."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(f"{path} is a file, not a directory", field=field)
    _check_creatable(path, field, f"cannot write into {path}")
    return path


def write_text_atomically(path, text: str, field: str = "--json") -> None:
    """Writes ``text`` to ``path`` through a temporary file in the same directory and a
    rename: the file is either the old one or the whole new one."""
    path = check_output_file(path, field)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", dir=path.parent, prefix=f".{path.name}.",
                                         suffix=".tmp", delete=False) as out:
            temporary = Path(out.name)
            out.write(text)
        os.replace(temporary, path)
    except OSError as error:
        if "temporary" in locals():
            temporary.unlink(missing_ok=True)
        raise InputError(f"cannot write {path} ({error.strerror})", field=field) from None


def json_text(data) -> str:
    """``data`` as indented JSON, with NaN and infinite numbers written as null (JSON
    has no such numbers: ``json.dumps`` would write a file strict readers reject)."""
    def finite(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {key: finite(item) for key, item in value.items()}
        if isinstance(value, (list, tuple)):
            return [finite(item) for item in value]
        return value

    return json.dumps(finite(data), indent=2, allow_nan=False)


def argument(check, convert=float):
    """An ``argparse`` type: ``convert`` the text, then ``check`` it (the field named by
    argparse). A bad value becomes argparse's one-line error."""
    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            kind = "an integer" if convert is int else "a number"
            raise argparse.ArgumentTypeError(f"expected {kind}, got {text!r}") from None
        try:
            return check(value)
        except InputError as error:
            raise argparse.ArgumentTypeError(error.reason) from None

    parse.__name__ = getattr(check, "__name__", "value")
    return parse


def _check_creatable(directory: Path, field: str, what: str) -> None:
    """``directory`` exists and is writable, or its nearest existing ancestor is."""
    existing = directory
    while not existing.exists() and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(f"{what}: {existing} is not a directory", field=field)
    if not os.access(existing, os.W_OK | os.X_OK):
        raise InputError(f"{what}: {existing} is not writable", field=field)


def _is_number(value) -> bool:
    return (isinstance(value, (int, float, np.integer, np.floating))
            and not isinstance(value, bool) and math.isfinite(value))
