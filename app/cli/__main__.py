"""`python -m app.cli` runs the command line."""

import sys

from app.cli.main import main

sys.exit(main())
