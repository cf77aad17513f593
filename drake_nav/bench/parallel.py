"""Runs independent simulations over the machine's cores, with a progress bar."""

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from multiprocessing import get_context

from tqdm import tqdm

from drake_nav.errors import InputError


def default_jobs() -> int:
    """One worker per core."""
    return os.cpu_count() or 1


def check_jobs(jobs: int) -> None:
    if jobs < 1:
        raise InputError(f"must be at least 1, got {jobs}", field="--jobs")


def map_parallel(function, arguments: list, jobs: int, desc: str) -> list:
    """[function(*a) for a in arguments], computed by ``jobs`` worker processes (spawned,
    so each has its own Drake state), in the order of ``arguments``; a progress bar on a
    terminal."""
    check_jobs(jobs)
    results = [None] * len(arguments)
    with ProcessPoolExecutor(jobs, mp_context=get_context("spawn")) as pool:
        futures = {pool.submit(function, *a): i for i, a in enumerate(arguments)}
        for future in tqdm(as_completed(futures), total=len(futures), desc=desc,
                           disable=None):
            results[futures[future]] = future.result()
    return results
