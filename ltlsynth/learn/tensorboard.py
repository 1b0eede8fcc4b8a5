"""TensorBoard event files beside metrics.csv: the same rows, as scalars, when tensorboard exists.

``ScalarLog`` mirrors every metrics.csv row into ``RUN_DIR/tensorboard/`` (one scalar per
column, global step = the row's ``env_steps``) so a run can be watched live with
``tensorboard --logdir RUN_DIR/tensorboard``. tensorboard is an optional dependency: without it
``ScalarLog`` writes nothing and says nothing, and metrics.csv stays the record of the run.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["ScalarLog"]


class ScalarLog:
    """Metrics rows as TensorBoard scalars in ``log_dir``; a silent no-op without tensorboard.

    ``purge_step``: events at this global step or later, left in ``log_dir`` by an earlier
    session, are hidden from readers (TensorBoard's crash/resume convention), so a resumed run
    shows no duplicated tail. Pass 0 for a fresh run, the checkpoint's step + 1 on resume.
    """

    def __init__(self, log_dir: str | Path, purge_step: int | None = None) -> None:
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:  # tensorboard not installed: metrics.csv is the only log
            self._writer: Any = None
            self.log_dir: Path | None = None
            return
        self.log_dir = Path(log_dir)
        self._writer = SummaryWriter(str(self.log_dir), purge_step=purge_step, flush_secs=30)

    @property
    def enabled(self) -> bool:
        """Whether event files are being written (tensorboard importable and log open)."""
        return self._writer is not None

    def append(self, row: dict[str, Any]) -> None:
        """Add one scalar per numeric column of ``row`` at global step ``row['env_steps']``."""
        if self._writer is None:
            return
        step = int(row["env_steps"])
        for name, value in row.items():
            try:
                v = float(value)
            except (TypeError, ValueError):
                continue
            self._writer.add_scalar(name, v, global_step=step)

    def close(self) -> None:
        """Flush and close the event file (safe to call more than once)."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
