"""Reading a run folder and its file formats (the lowest analysis layer: imports no other)."""
