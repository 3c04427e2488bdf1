"""The entry of analysis.json, as its readers recognise it: {"value", "sem", "window",
"window_of", "theory", "theory_label", "label"} (written by analysis/stages/analyse.py entry())."""


def is_entry(item) -> bool:
    return isinstance(item, dict) and "value" in item and "sem" in item
