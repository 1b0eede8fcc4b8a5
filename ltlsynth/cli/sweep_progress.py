"""What a sweep shows while it runs, on stderr: one line per finished run, an overall progress
bar (tqdm, on a terminal), and with ``--watch`` a live table of every run, read from the run
folders' metrics.csv (redrawn in place on a terminal, every half minute into a file or pipe).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TextIO

from ltlsynth.learn.sweep_plan import Job
from ltlsynth.learn.sweep_state import latest

__all__ = ["Progress", "describe"]

WATCH_TTY_S = 2.0
"""Seconds between two redraws of the live table on a terminal."""
WATCH_PIPE_S = 30.0
"""Seconds between two live tables written into a file or a pipe."""
RECENT = 8
"""Finished-run lines kept under the live table on a terminal."""


def describe(rec: dict[str, Any]) -> str:
    """A finished run in a few words: its success, target and training, or why it has none."""
    status = rec.get("status")
    if status in ("ok", "skipped"):
        t = rec.get("target") or {}
        rate = t.get("rate")
        if rate is None:
            reached = ""
        elif t.get("reached"):
            reached = f"; {rate:.0%} after {t['wall_s']:.0f} s, {t['grad_steps']:,} grad steps"
        else:
            reached = f"; {rate:.0%} not reached"
        head = "finished before: " if status == "skipped" else ""
        resumed = " (resumed from its checkpoint)" if rec.get("resumed") else ""
        return (
            f"{head}success {rec['success_rate']:.1%} (fail {rec['fail_rate']:.1%}, time-out "
            f"{rec['timeout_rate']:.1%}){reached}; {rec['grad_steps']:,} gradient steps in "
            f"{rec['train_s']:.0f} s{resumed}"
        )
    return f"{status}: {rec['error']}" if rec.get("error") else str(status)


class Progress:
    """The progress of a sweep of ``jobs`` writing under ``out``: ``done`` per finished run,
    ``tick`` between (the live table), ``close`` at the end."""

    def __init__(
        self,
        jobs: Sequence[Job],
        out: Path,
        *,
        bar: bool,
        watch: bool,
        stream: TextIO | None = None,
    ) -> None:
        self.jobs, self.out = list(jobs), Path(out)
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.watch = watch
        self.records: dict[str, dict[str, Any]] = {}
        self.lines: list[str] = []
        self.started = time.monotonic()
        self.next_watch = self.started + (WATCH_TTY_S if self.tty else WATCH_PIPE_S)
        self.bar = None
        if bar and self.tty and not watch:
            from tqdm import tqdm

            self.bar = tqdm(
                total=len(self.jobs), unit="run", desc="sweep", dynamic_ncols=True, file=self.stream
            )

    def done(self, rec: dict[str, Any]) -> None:
        """Note a finished run: its line, the bar one step on."""
        self.records[rec["name"]] = rec
        line = (
            f"[{len(self.records)}/{len(self.jobs)} {time.monotonic() - self.started:5.0f} s] "
            f"{rec['name']}: {describe(rec)}"
        )
        self.lines.append(line)
        if self.bar is not None:
            self.bar.write(line, file=self.stream)
            self.bar.update(1)
        elif not (self.watch and self.tty):
            print(line, file=self.stream, flush=True)

    def tick(self) -> None:
        """With --watch, the live table when it is due."""
        now = time.monotonic()
        if not self.watch or now < self.next_watch:
            return
        self.next_watch = now + (WATCH_TTY_S if self.tty else WATCH_PIPE_S)
        text = self.live_table()
        if self.tty:
            text = "\x1b[H\x1b[J" + text + "\n\n" + "\n".join(self.lines[-RECENT:])
        print(text, file=self.stream, flush=True)

    def live_table(self) -> str:
        """Every run: finished (its success), training (seconds, gradient steps, best greedy
        check so far) or waiting."""
        head = f"sweep: {len(self.records)}/{len(self.jobs)} runs finished after "
        rows = [head + f"{time.monotonic() - self.started:.0f} s", ""]
        rows += ["| run | state | trained | grad steps | best check |", "|---|---|---|---|---|"]
        for job in self.jobs:
            rec = self.records.get(job.name)
            now = None if rec is not None else latest(self.out / job.name)
            if rec is not None:
                state, trained, steps, check = describe(rec)[:60], "", "", ""
            elif now is None:
                state, trained, steps, check = "waiting", "", "", ""
            else:
                seconds, row = now
                best = row.get("best_check") or ""
                state, trained = "training", f"{seconds:.0f} s"
                steps = f"{int(float(row.get('grad_steps') or 0)):,}"
                check = f"{float(best):.1%}" if best and best != "nan" else "—"
            rows.append(f"| {job.name} | {state} | {trained} | {steps} | {check} |")
        return "\n".join(rows)

    def close(self) -> None:
        """Close the bar."""
        if self.bar is not None:
            self.bar.close()
            self.bar = None
