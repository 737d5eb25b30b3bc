import sys

from ilc.app.cli import main

sys.exit(main())
