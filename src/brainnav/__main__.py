import sys

from brainnav.cli import main

sys.exit(main())
