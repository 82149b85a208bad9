"""``python -m handplan.run.cli``: the ``handplan`` command."""

from handplan.run.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
