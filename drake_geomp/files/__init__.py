"""Reading input files and writing outputs: atomic writes, size-checked reads, output paths, results with provenance."""
