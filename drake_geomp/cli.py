"""``python -m drake_geomp.cli``: the command line (drake_geomp.app.cli), also for console scripts installed before it moved."""

from .app.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
