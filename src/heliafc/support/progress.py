"""The one progress bar of heliafc (rich, on standard error)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

__all__ = ["progress_bar"]


@contextmanager
def progress_bar(
    description: str, total: int, enabled: bool = True, completed: int = 0
) -> Iterator[Callable[[str], None]]:
    """A bar for ``total`` items; yields ``advance(label)``, which counts one item done.

    With ``enabled=False`` nothing is drawn and ``advance`` does nothing, so
    callers need no second code path.
    """
    if not enabled:
        yield lambda label: None
        return
    from rich.console import Console
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    bar = Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        TextColumn("{task.completed}/{task.total}"),
        TimeElapsedColumn(),
        console=Console(stderr=True),
    )
    task = bar.add_task(description, total=total, completed=completed)

    def advance(label: str) -> None:
        bar.update(task, advance=1, description=f"{description}: {label}" if label else description)

    with bar:
        yield advance
