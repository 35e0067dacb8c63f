"""`python -m notchtube.app.cli`: the `notchtube` command."""

import sys

from notchtube.app.cli import main

sys.exit(main())
