"""`python -m curricdsl` is `curricc`."""

import sys

from curricdsl.cli import main

sys.exit(main())
