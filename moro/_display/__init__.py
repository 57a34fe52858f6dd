"""Notebook and terminal displays: HTML tables, DH tables, progress bars, time-series summaries."""
