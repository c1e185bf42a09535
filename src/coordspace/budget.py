"""Budgets checked before work: memory, output size and plan duration.

Every job that can grow without bound with a user's input (map resolution, export rate,
animation frames and dpi, the duration of a plan) estimates its size first and refuses,
with a :class:`~coordspace.exceptions.ResourceLimitError`, when the estimate exceeds the
budget. ``Budget(force=True)`` (the CLI's ``--force``) lifts every limit.
"""

from __future__ import annotations

from dataclasses import dataclass

from coordspace.exceptions import ResourceLimitError

__all__ = ["DEFAULT_BUDGET", "Budget"]


@dataclass(frozen=True)
class Budget:
    """Limits on one job.

    Attributes:
        memory_bytes: Largest estimated working memory [bytes] (default 2 GB).
        output_bytes: Largest estimated size of the files written [bytes] (default 200 MB).
        max_duration_s: Longest plan [s] that is exported (default 600 s).
        force: Lift every limit (the CLI's ``--force``).
    """

    memory_bytes: float = 2e9
    output_bytes: float = 200e6
    max_duration_s: float = 600.0
    force: bool = False

    def check_memory(self, what: str, estimate: float, hint: str = "") -> None:
        """Refuse ``what`` when its estimated memory [bytes] exceeds the budget."""
        if not self.force and estimate > self.memory_bytes:
            raise ResourceLimitError(what, estimate, self.memory_bytes, "memory", hint)

    def check_output(self, what: str, estimate: float, hint: str = "") -> None:
        """Refuse ``what`` when its estimated output [bytes] exceeds the budget."""
        if not self.force and estimate > self.output_bytes:
            raise ResourceLimitError(what, estimate, self.output_bytes, "output", hint)

    def check_duration(self, what: str, duration: float, hint: str = "") -> None:
        """Refuse ``what`` when it lasts longer [s] than the budget allows."""
        if not self.force and not duration <= self.max_duration_s:
            raise ResourceLimitError(what, duration, self.max_duration_s, "duration", hint)


DEFAULT_BUDGET = Budget()
"""The budget used when none is given."""
