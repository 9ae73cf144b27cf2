"""`python -m occupant_ros.cli`: the same as the `occupant` command."""

import sys

from . import main

sys.exit(main())
