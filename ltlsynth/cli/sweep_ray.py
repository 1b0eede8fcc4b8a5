"""The sweep's engine: one Ray Core task per training, on an embedded local Ray or a cluster.

Embedded (no address): ``ray.init`` with as many CPUs as the machine gives this process, so
that as many trainings run at once as there are cores, and shut down at the end. With an
address (``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``) the same tasks go to that cluster.
Each task asks for as many CPUs as its config's torch threads (1 by default), so Ray never
runs more torch threads than cores. A worker that dies (killed, out of memory, a lost node) is
retried by Ray (``max_retries``), and the retry resumes the run from its last checkpoint. On
Ctrl-C (or SIGTERM) every task is cancelled: a running training gets Ray's interrupt, saves its
checkpoint and returns; then the error goes on to the caller. Ray is imported here only, so
that the rest of ltlsynth runs without it.
"""

from __future__ import annotations

import contextlib
import logging
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any

from ltlsynth.errors import LtlsynthError
from ltlsynth.learn.sweep_plan import Job, RunOptions

__all__ = ["INSTALL", "RayEngine", "import_ray", "local_cores"]

INSTALL = "pip install 'ltlsynth[ray]'"
"""How to install the engine (the ``ray`` extra: Ray Core and its client, no torch)."""
TICK_S = 1.0
"""Seconds between two looks at the running tasks (progress, ``--watch``)."""
STOP_WAIT_S = 120.0
"""Seconds a stopped sweep waits for its trainings to save their checkpoints."""
OBJECT_STORE = 128 * 2**20
"""Bytes of the embedded Ray's object store: tasks pass only small records through it."""


def import_ray() -> Any:
    """The ``ray`` module; LtlsynthError saying how to install it where it is missing."""
    try:
        import ray
    except ImportError:
        raise LtlsynthError(
            f"sweep runs on Ray, which is not installed; install it: {INSTALL}"
        ) from None
    return ray


def local_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1."""
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


@contextlib.contextmanager
def _ignoring_signals() -> Iterator[None]:
    """SIGINT and SIGTERM ignored in the block (a second Ctrl-C cannot cut the stop short)."""
    old = {}
    for s in (signal.SIGINT, signal.SIGTERM):
        with contextlib.suppress(ValueError):  # not the main thread
            old[s] = signal.signal(s, signal.SIG_IGN)
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


class RayEngine:
    """Runs a sweep's jobs as Ray tasks: ``address`` None starts an embedded Ray of ``workers``
    CPUs (default: the cores); ``retries`` is how often a task whose worker died is retried."""

    def __init__(self, address: str | None = None, workers: int | None = None, retries: int = 3):
        self.address, self.retries = address, retries
        self.workers = workers or local_cores()

    def _start(self, ray: Any) -> None:
        """Start or join Ray, keeping this process's SIGTERM handler (``ray.init`` replaces it
        with an exit that would skip the checkpoints' save)."""
        quiet = {"logging_level": logging.ERROR, "log_to_driver": False}
        term = signal.getsignal(signal.SIGTERM)
        try:
            if self.address is None:
                os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")  # no report of its own
                ray.init(
                    num_cpus=self.workers,
                    include_dashboard=False,
                    object_store_memory=OBJECT_STORE,
                    **quiet,
                )
            else:
                ray.init(address=self.address, **quiet)
        except Exception as exc:  # Ray raises bare Exceptions for a node that did not start
            first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:200]
            if self.address:
                raise LtlsynthError(
                    f"--address {self.address}: cannot connect to a Ray cluster ({first})"
                ) from None
            raise LtlsynthError(
                f"cannot start a local Ray ({first}); on a busy machine Ray's agents can miss "
                "its 15 s start-up limit: try again, or start Ray once with ray start --head "
                "and pass --address auto"
            ) from None
        finally:
            with contextlib.suppress(ValueError, TypeError):  # not the main thread
                signal.signal(signal.SIGTERM, term)

    def _result(self, ray: Any, ref: Any, job: Job, out: Path) -> dict[str, Any]:
        """The task's record, or a record saying how it ended without one."""
        from ltlsynth.cli.sweep_task import job_record

        try:
            return ray.get(ref)
        except ray.exceptions.TaskCancelledError:
            return job_record(job, out, "not started")
        except ray.exceptions.RayTaskError as exc:
            cause = exc.cause if exc.cause is not None else exc
            error = f"internal error: {type(cause).__name__}: {cause}"
            return job_record(job, out, "failed", " ".join(error.split())[:300])
        except ray.exceptions.RayError as exc:
            kind = type(exc).__name__
            error = f"its worker was lost {self.retries + 1} times ({kind}); rerun to resume it"
            return job_record(job, out, "failed", error)

    def run(
        self,
        jobs: Sequence[Job],
        options: RunOptions,
        out: Path,
        on_done: Callable[[dict[str, Any]], None],
        on_tick: Callable[[], None] | None = None,
    ) -> None:
        """Run every job, calling ``on_done`` with each record as it finishes (and ``on_tick``
        about every second); on KeyboardInterrupt stop them all, report what they returned,
        and raise it again."""
        from ltlsynth.cli.sweep_task import run_job

        ray = import_ray()
        self._start(ray)
        try:
            task = ray.remote(run_job)
            refs = {
                task.options(
                    num_cpus=job.config.threads,
                    max_retries=self.retries,
                    retry_exceptions=False,
                    name=job.name,
                ).remote(job, options, str(out)): job
                for job in jobs
            }
            pending = list(refs)
            try:
                while pending:
                    ready, pending = ray.wait(pending, num_returns=1, timeout=TICK_S)
                    for ref in ready:
                        on_done(self._result(ray, ref, refs[ref], out))
                    if on_tick is not None:
                        on_tick()
            except KeyboardInterrupt:
                with _ignoring_signals():
                    for ref in pending:
                        ray.cancel(ref)
                    if pending:
                        ready, _ = ray.wait(pending, num_returns=len(pending), timeout=STOP_WAIT_S)
                        for ref in ready:
                            on_done(self._result(ray, ref, refs[ref], out))
                raise
        finally:
            with _ignoring_signals():
                ray.shutdown()
