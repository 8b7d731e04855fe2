"""One small executor interface for lists of independent runs.

``executor.map(function, items)`` yields ``(index, result)`` as runs finish, in
any order; callers sort by index.  Three implementations:

* :class:`SerialExecutor` - in this process (one worker, for debugging and tests);
* :class:`ProcessExecutor` - all cores of this machine (the default);
* :class:`DaskExecutor` - an existing Dask cluster (``softsoil[dask]`` extra).

``function`` and ``items`` must be picklable (top-level functions, plain data).
"""
from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Iterable, Iterator, Protocol


class Executor(Protocol):
    """Runs ``function(item)`` for every item; yields ``(index, result)``."""

    workers: int

    def map(self, function: Callable, items: Iterable) -> Iterator[tuple[int, object]]:
        ...


class SerialExecutor:
    """Runs everything in this process, in order."""

    workers = 1

    def map(self, function, items):
        for i, item in enumerate(items):
            yield i, function(item)


class ProcessExecutor:
    """A pool of worker processes on this machine.

    Parameters
    ----------
    workers : int or None
        Number of processes; None = every core (``os.cpu_count()``).
    """

    def __init__(self, workers: int | None = None):
        count = os.cpu_count() or 1
        if workers is not None and not (isinstance(workers, int) and 1 <= workers <= 1024):
            raise ValueError(f"workers = {workers!r} is outside the valid range [1, 1024]")
        self.workers = workers or count

    def map(self, function, items):
        items = list(items)
        if self.workers == 1 or len(items) <= 1:
            yield from SerialExecutor().map(function, items)
            return
        with ProcessPoolExecutor(max_workers=min(self.workers, len(items))) as pool:
            futures = {pool.submit(function, item): i for i, item in enumerate(items)}
            try:
                for future in as_completed(futures):
                    yield futures[future], future.result()
            except BaseException:
                for future in futures:      # a failed run stops the rest, not only itself
                    future.cancel()
                raise


class DaskExecutor:
    """Runs on an existing Dask scheduler at ``address`` (e.g. ``tcp://host:8786``)."""

    def __init__(self, address: str, timeout: float = 10.0):
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - depends on the install
            raise ValueError("--dask needs the Dask extra: pip install 'softsoil[dask]'") from None
        try:
            self.client = Client(address, timeout=timeout)
        except (OSError, TimeoutError) as err:
            raise ValueError(f"--dask = {address!r}: no Dask scheduler answered ({err})") from None
        self.workers = max(1, sum(self.client.nthreads().values()))

    def map(self, function, items):
        from distributed import as_completed as dask_completed
        items = list(items)
        futures = self.client.map(function, items, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for future in dask_completed(futures):
            yield index[future.key], future.result()

    def close(self) -> None:
        """Disconnect from the scheduler (the cluster keeps running)."""
        self.client.close()


def make_executor(workers: int | None = None, dask: str | None = None) -> Executor:
    """The executor for command-line flags ``--workers N`` / ``--dask ADDRESS``."""
    if dask:
        return DaskExecutor(dask)
    if workers == 1:
        return SerialExecutor()
    return ProcessExecutor(workers)
