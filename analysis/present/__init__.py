"""Presentation: figures, the report and its pages, drawn from stored results."""
