"""Where the cases run: this process (serial), a local process pool, or a Dask distributed cluster.

Each executor is a generator of (case, result) pairs in completion order; every one calls the same pure
execute.run_case, so the numbers are the same whichever runs them. The pool uses the forkserver start
method (no fork of a process that may hold threads); its workers ignore SIGINT, so Ctrl-C reaches only
the parent, which stops handing out cases and ends the workers. Dask is imported only by `dask_cases`.
"""
from __future__ import annotations

import multiprocessing
import signal
from collections.abc import Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

from hil_sim.campaign.cases import Case
from hil_sim.campaign.execute import run_case


class ExecutorUnavailable(RuntimeError):
    """An executor that cannot start here (e.g. Dask not installed); the message says what to do."""


def serial_cases(cases: Sequence[Case], wall_limit_s: float | None) -> Iterator[tuple[Case, dict]]:
    for case in cases:
        yield case, run_case(case, wall_limit_s=wall_limit_s)


def _ignore_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def pool_cases(cases: Sequence[Case], workers: int, wall_limit_s: float | None) -> Iterator[tuple[Case, dict]]:
    """Cases on `workers` local processes; at most 2 x workers cases are queued at a time."""
    context = multiprocessing.get_context("forkserver")
    executor = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_ignore_sigint)
    pending = {}
    queue = iter(cases)
    clean = False
    try:
        for case in queue:
            pending[executor.submit(run_case, case, None, wall_limit_s)] = case
            if len(pending) >= 2 * workers:
                break
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                case = pending.pop(future)
                next_case = next(queue, None)
                if next_case is not None:
                    pending[executor.submit(run_case, next_case, None, wall_limit_s)] = next_case
                yield case, _result(case, future)
        clean = True
    finally:
        if clean:
            executor.shutdown(wait=True)
        else:       # interrupted: drop the queued cases and end the running ones now
            processes = list((getattr(executor, "_processes", None) or {}).values())
            executor.shutdown(wait=False, cancel_futures=True)
            for process in processes:
                process.terminate()


def _result(case: Case, future) -> dict:
    try:
        return future.result()
    except Exception as exc:      # the worker process died (run_case itself never raises)
        return {"case": case.case, "status": "error", "error": f"{type(exc).__name__}: {exc}", "wall_s": None}


def dask_cases(cases: Sequence[Case], address: str, workers: int,
               wall_limit_s: float | None) -> Iterator[tuple[Case, dict]]:
    """Cases on a Dask cluster: `address` of a scheduler, or "local" for a LocalCluster of `workers`
    single-threaded worker processes started here."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise ExecutorUnavailable("--dask needs Dask distributed: pip install -e '.[cluster]'") from None
    cluster = None
    try:
        if address == "local":
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
        else:
            client = Client(address)
    except OSError as exc:
        if cluster is not None:
            cluster.close()
        raise ExecutorUnavailable(f"--dask {address}: cannot reach the scheduler ({exc})") from None
    try:
        by_key = {}
        futures = []
        for case in cases:
            future = client.submit(run_case, case, None, wall_limit_s, pure=False)
            by_key[future.key] = case
            futures.append(future)
        for future in as_completed(futures):
            case = by_key[future.key]
            yield case, _result(case, future)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
