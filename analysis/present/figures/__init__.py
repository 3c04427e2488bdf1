"""Figures of the project: shared style (style.py) and one module per group of figures."""
