import sys

from eild_lmp.cli import main

sys.exit(main())
