"""A `Sweep` on a Dask cluster: chunks of variants as tasks, the table gathered in order.

Any `dask.distributed` client will do: a `LocalCluster` on one machine, a Slurm or PBS cluster
through dask-jobqueue, a Kubernetes one. Each task runs a contiguous range of variants in Rust
with the GIL released; since variant k depends on k and the seed alone, the gathered table is
byte for byte the one `cargo xtask sweep` writes for the same sweep.

    from dask.distributed import Client, LocalCluster
    from hri_impedance import Sweep
    from hri_impedance.dask import run_sweep

    sweep = Sweep(grid=["inner.k1=5,10"], vary=["inner.kappa_e_m=0.8:2.0"], n=500)
    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        run_sweep(client, sweep, path="sweep.csv")

This module imports nothing of Dask itself: it only calls the client it is given.
"""

from __future__ import annotations

import math
import os
from typing import Any, Optional

from . import HriError, Sweep, __version__

__all__ = ["run_sweep", "chunks"]


def chunks(n: int, size: int) -> list[tuple[int, int]]:
    """The ranges `[start, stop)` of `size` variants (the last one shorter) covering `0..n`."""
    if size < 1:
        raise ValueError(f"chunk = {size}: give at least 1 variant per task")
    return [(a, min(a + size, n)) for a in range(0, n, size)]


def _run_chunk(sweep: Sweep, start: int, stop: int, threads: int) -> tuple[str, str, str]:
    """On a worker: the rows of variants start..stop, with the worker's sweep hash and package
    version (checked by the client against its own)."""
    return sweep.hash, __version__, sweep.rows(start, stop, threads)


def run_sweep(
    client: Any,
    sweep: Sweep,
    *,
    chunk: Optional[int] = None,
    threads_per_task: int = 1,
    path: Optional[str | os.PathLike[str]] = None,
) -> Optional[str]:
    """Run `sweep` on the cluster of `client` (a `dask.distributed.Client`).

    chunk: variants per task (default: about four tasks per worker thread, at most 1024 per
        task, so that the cluster stays busy to the end and a lost task costs little).
    threads_per_task: Rust threads per task (1 suits a worker with one thread per core; give
        more to a worker with fewer Dask threads than cores).
    path: write the table there as the chunks arrive in order (into a temporary file renamed
        into place when whole) and return None; memory then holds only the chunks done but not
        yet written. Without it, return the table as a string.

    Raises HriError if a worker computes another sweep than this one (a different version of
    hri_impedance installed on it) and whatever a task raised.
    """
    n = len(sweep)
    if chunk is None:
        workers = max(1, sum(client.nthreads().values()))
        chunk = max(1, min(1024, math.ceil(n / (4 * workers))))
    parts = chunks(n, chunk)
    # The sweep travels once to every worker (it pickles as its arguments), not once per task.
    # A key of its own (hash=False): a second run of an equal sweep must not share, and then
    # release, the first one's copy.
    [remote] = client.scatter([sweep], broadcast=True, hash=False)
    futures = [
        client.submit(_run_chunk, remote, a, b, threads_per_task, pure=False) for a, b in parts
    ]
    # Written beside `path` and renamed into place when whole: an interrupted run leaves the
    # previous file (or none) under the name, never a truncated table.
    tmp = None if path is None else f"{os.fspath(path)}.tmp-{os.getpid()}"
    out = open(tmp, "w", newline="", encoding="utf-8") if tmp is not None else None
    pieces: list[str] = []
    try:
        write = out.write if out is not None else pieces.append
        write(sweep.header())
        for (a, b), f in zip(parts, futures):
            sweep_hash, version, rows = f.result()
            if sweep_hash != sweep.hash:
                raise HriError(
                    f"variants {a}..{b}: a worker computed sweep {sweep_hash[:12]} (hri_impedance "
                    f"{version}), not {sweep.hash[:12]} ({__version__}): install the same "
                    "hri_impedance on every worker"
                )
            write(rows)
            f.release()
    except BaseException:
        for f in futures:
            f.cancel()
        if out is not None and tmp is not None:
            out.close()
            os.remove(tmp)
        raise
    if out is not None and tmp is not None and path is not None:
        out.flush()
        os.fsync(out.fileno())
        out.close()
        os.replace(tmp, path)
        return None
    return "".join(pieces)
