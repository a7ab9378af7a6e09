"""The one progress bar of heliafc (rich, on standard error)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import Protocol

__all__ = ["Advance", "progress_bar"]


class Advance(Protocol):
    """``advance(label)`` counts one item done; ``advance(label, 0)`` only relabels the bar."""

    def __call__(self, label: str, steps: int = 1) -> None: ...


@contextmanager
def progress_bar(
    description: str,
    total: int,
    enabled: bool = True,
    completed: int = 0,
    remaining: bool = False,
) -> Iterator[Advance]:
    """A bar for ``total`` items; yields ``advance(label)``, which counts one item done
    (``advance(label, steps)`` counts ``steps``; 0 shows a new label only).

    With ``enabled=False`` nothing is drawn and ``advance`` does nothing, so
    callers need no second code path. ``completed`` items count as done from the
    start; ``remaining=True`` also shows the estimated time left.
    """
    if not enabled:
        yield lambda label, steps=1: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        Progress,
        ProgressColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    columns: list[str | ProgressColumn] = [
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
    ]
    if remaining:
        columns += [TextColumn("elapsed,"), TimeRemainingColumn(), TextColumn("left")]
    bar = Progress(*columns, console=Console(stderr=True))
    task = bar.add_task(description, total=total, completed=completed)

    def advance(label: str, steps: int = 1) -> None:
        bar.update(
            task, advance=steps, description=f"{description}: {label}" if label else description
        )

    with bar:
        yield advance
