"""A run's verdict: one type for every test's validity checks, and the one way a summary writes it.

Each test measures a few shares (of the breaks near the platens, at mid-span, ...), judges
them against its criteria and says, for every criterion a run fails, why. The test's module
builds a :class:`Validity`; ``summary.json`` holds :meth:`Validity.to_dict`; readers of a run
directory (the study, the envelope, a batch) take it back with :meth:`Validity.of`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

#: the indentation of a reason under the summary's validity line
_REASON = "                - "


@dataclass(frozen=True)
class Validity:
    """Whether a run measured what its test measures.

    Attributes
    ----------
    shares : dict of str to float or None
        The measured shares the criteria judge [-], in the order the summary shows them; None where
        nothing could be measured (no break before the peak, say).
    reasons : tuple of str
        One sentence per failed criterion, with the measured value and the limit; none: valid.
    counts : dict of str to int
        The counts behind the shares (breaks before or after the peak, ...).
    criteria : dict
        The limits the shares were judged by.
    """

    shares: dict[str, float | None]
    reasons: tuple[str, ...] = ()
    counts: dict[str, int] = field(default_factory=dict)
    criteria: dict = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        return not self.reasons

    def with_check(self, key: str, share: float | None, reason: str | None, criteria: dict) -> "Validity":
        """This verdict and one more check (a test that adds a criterion to another's, e.g. the triaxial
        test's confinement to the UCS test's ends): ``reason`` None when it passes."""
        return Validity({**self.shares, key: share}, self.reasons + ((reason,) if reason else ()),
                        dict(self.counts), {**self.criteria, **criteria})

    def to_dict(self) -> dict:
        """``summary.json``'s ``validity``: the shares, ``valid``, ``reasons``, the counts, ``criteria``."""
        return {**self.shares, "valid": self.valid, "reasons": list(self.reasons), **self.counts,
                "criteria": dict(self.criteria)}

    @classmethod
    def from_dict(cls, d: dict) -> "Validity":
        """The inverse of :meth:`to_dict` (integers are counts; floats and None are shares).

        A stored ``valid = false`` without reasons stays invalid, with a reason that says so.
        """
        rest = {k: v for k, v in d.items() if k not in ("valid", "reasons", "criteria")}
        counts = {k: v for k, v in rest.items() if isinstance(v, int) and not isinstance(v, bool)}
        reasons = tuple(d.get("reasons") or ())
        if not reasons and d.get("valid") is False:
            reasons = ("invalid (the summary gives no reason)",)
        return cls({k: v for k, v in rest.items() if k not in counts}, reasons, counts, dict(d.get("criteria") or {}))

    @classmethod
    def of(cls, summary: dict | None) -> "Validity | None":
        """The verdict in a run's summary (None: the run has none, e.g. it failed before its peak)."""
        v = (summary or {}).get("validity")
        return cls.from_dict(v) if v else None

    def lines(self, labels: Sequence[tuple[str, str]]) -> list[str]:
        """The summary's validity line (each labelled share in per cent) and one line per reason.

        ``labels``: ``(share key, what it counts)`` pairs, the test's ``validity_labels``.
        """
        def pct(key):
            value = self.shares.get(key)
            return "n/a" if value is None else f"{value:.0%}"

        head = "valid" if self.valid else "INVALID"
        return ([f"  validity      {head}: " + ", ".join(f"{label} {pct(key)}" for key, label in labels)]
                + [_REASON + r for r in self.reasons])

    @classmethod
    def holds(cls, summary: dict | None) -> bool:
        """Whether a run's summary has a verdict and it is valid (a run without one is not)."""
        v = cls.of(summary)
        return bool(v and v.valid)

    def describe(self) -> str:
        """``valid`` or ``invalid: reason; reason`` (one line, for tables and logs)."""
        return "valid" if self.valid else "invalid: " + "; ".join(self.reasons)


__all__ = ["Validity"]
