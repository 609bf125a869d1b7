"""The static report: figures (data in, matplotlib Figure out) and the HTML page."""

from .report import build_report

__all__ = ["build_report"]
