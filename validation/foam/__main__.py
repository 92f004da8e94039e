"""``python -m validation.foam run|sample ...``: the command line of ``validation.foam.cli``."""
import sys

from validation.foam.cli import main

sys.exit(main())
