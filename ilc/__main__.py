import sys

from ilc.cli.main import main

sys.exit(main())
