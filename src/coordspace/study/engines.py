"""Where a study's variants run: one small interface, :class:`concurrent.futures.Executor`.

* :class:`SerialExecutor`: in this process, one variant after the other (the default);
* local processes: a :class:`~concurrent.futures.ProcessPoolExecutor` (``--workers N``);
* Dask: an existing cluster (``--scheduler tcp://host:8786``, or ``address:`` in the study
  file) or a new ``LocalCluster`` (``--dask``), through ``Client.get_executor()``. Dask is
  the optional extra ``pip install 'coordspace[dask]'``.

Any other executor (an MPI pool, a cloud batch service) that takes ``submit(fn, task)`` and
returns :class:`concurrent.futures.Future` objects can be given to
:func:`~coordspace.study.run.run_study` as it is.

On every engine but the serial one each variant plans with one numba thread (the task sets
it: numba's setting is per thread), so that N workers share N cores without
oversubscription; local processes are started with ``spawn`` (numba's thread pools do not
survive a ``fork``); LocalCluster workers start with ``NUMBA_NUM_THREADS=1``.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import os
import signal
from collections.abc import Iterator
from concurrent.futures import Executor, Future, ProcessPoolExecutor

from coordspace.exceptions import EngineError

__all__ = ["DASK_EXTRA", "LOCAL_CLUSTER_CONFIG", "EngineError", "SerialExecutor", "open_executor",
           "worker_setup"]

#: How to install the Dask engine.
DASK_EXTRA = "pip install 'coordspace[dask]'"
#: Most local worker processes accepted.
MAX_WORKERS = 512
#: Dask settings of a LocalCluster. Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_ =
#: 65536, which makes glibc hand freed memory back at once: numpy's many fresh arrays then
#: fault their pages in again, and a plan takes ~1.5× as long (allocation-bound numpy 3×);
#: the statistical profiler samples every thread's stack each 10 ms under the GIL. A
#: LocalCluster runs without both; configure a cluster of your own the same way.
LOCAL_CLUSTER_CONFIG = {"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
                        "distributed.worker.profile.enabled": False}
# seconds to wait for a Dask scheduler to answer
_CONNECT_TIMEOUT = 10


class SerialExecutor(Executor):
    """Runs each submitted call at once, in this process (a finished future per call)."""

    def __init__(self):
        self._shutdown = False

    def submit(self, fn, /, *args, **kwargs) -> Future:
        """Run ``fn(*args, **kwargs)`` now; its result (or exception) in a done future."""
        if self._shutdown:
            raise RuntimeError("cannot schedule new futures after shutdown")
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:
            future.set_exception(exc)
        return future

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """No more calls are accepted."""
        self._shutdown = True


def worker_setup() -> None:
    """A worker process's start: one numba thread (the workers share the cores).

    Ctrl-C is left to the main process, which stops the workers (else each would print a
    traceback).
    """
    # not NUMBA_NUM_THREADS: numba is imported by now, and a changed value makes its next
    # compilation fail ("cannot set NUMBA_NUM_THREADS ... once the threads have been launched")
    with contextlib.suppress(ValueError):  # only a main thread may set it
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(ImportError, ValueError):
        import numba

        numba.set_num_threads(1)


def _stop_processes(pool: ProcessPoolExecutor) -> None:
    """Stop a process pool at once (an interrupt): its running variants are not waited for."""
    processes = list((getattr(pool, "_processes", None) or {}).values())  # before shutdown
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        with contextlib.suppress(Exception):
            process.terminate()


def _dask():
    try:
        import distributed
    except ImportError:
        raise EngineError(f"the Dask engine needs dask and distributed: {DASK_EXTRA}") from None
    return distributed


def _check_workers(workers: int | None) -> None:
    if workers is not None and not 1 <= workers <= MAX_WORKERS:
        raise EngineError(f"--workers must be an integer from 1 to {MAX_WORKERS}, got {workers}")


@contextlib.contextmanager
def _dask_executor(address: str | None, workers: int | None) -> Iterator[Executor]:
    distributed = _dask()
    import dask

    with contextlib.ExitStack() as stack:
        if address is None:
            stack.enter_context(dask.config.set(LOCAL_CLUSTER_CONFIG))
            cluster = stack.enter_context(distributed.LocalCluster(
                n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                processes=True, dashboard_address=None, silence_logs=logging.CRITICAL,
                env={"NUMBA_NUM_THREADS": "1"}))
            client = stack.enter_context(distributed.Client(cluster))
            client.run(worker_setup)  # our own workers; a cluster of yours is left as it is
        else:
            try:
                client = stack.enter_context(distributed.Client(address,
                                                                timeout=_CONNECT_TIMEOUT))
            except (OSError, TimeoutError, ValueError) as exc:
                raise EngineError(f"cannot reach the Dask scheduler at {address} "
                                  f"({type(exc).__name__}: {exc}); is it running, and is the "
                                  "address scheme://host:port?") from None
        executor = client.get_executor(pure=False)
        try:
            yield executor
        finally:
            executor.shutdown(wait=False)


@contextlib.contextmanager
def open_executor(workers: int | None = None, scheduler: str | None = None,
                  dask: bool = False) -> Iterator[Executor]:
    """The executor of a study run, shut down on leaving the ``with`` block.

    Args:
        workers: Local worker processes (``None`` or 1 with neither ``scheduler`` nor
            ``dask``: serial, in this process); with ``dask``, the LocalCluster's workers
            (default: one per core).
        scheduler: A Dask scheduler's address (``tcp://host:8786``).
        dask: A Dask ``LocalCluster`` (when no ``scheduler`` is given).

    Raises:
        EngineError: Dask is not installed, the scheduler cannot be reached, or ``workers``
            is out of range.
    """
    _check_workers(workers)
    if scheduler is not None or dask:
        with _dask_executor(scheduler, workers) as executor:
            yield executor
        return
    if workers is None or workers == 1:
        yield SerialExecutor()
        return
    pool = ProcessPoolExecutor(max_workers=workers, initializer=worker_setup,
                               mp_context=multiprocessing.get_context("spawn"))
    try:
        yield pool
    except BaseException:
        _stop_processes(pool)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
