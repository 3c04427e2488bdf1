"""Reading and writing the files of a run folder (formats: ARCHITECTURE.md)."""
