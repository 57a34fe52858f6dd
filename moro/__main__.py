"""``python -m moro``: the moro command line (see :mod:`moro.cli`)."""

from moro.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
