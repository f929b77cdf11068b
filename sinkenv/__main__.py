"""``python -m sinkenv`` is the ``sinkenv`` console script."""

from sinkenv.cli import main

raise SystemExit(main())
