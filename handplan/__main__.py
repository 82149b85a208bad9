"""``python -m handplan``: the handplan command."""

from handplan.run.cli import main

raise SystemExit(main())
