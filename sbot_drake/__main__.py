"""`python -m sbot_drake`: the same as the `sbot-drake` command."""
from sbot_drake.cli import main

raise SystemExit(main())
