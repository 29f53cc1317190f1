"""`python -m papercut_compiler`: the same CLI as `papercut`."""

import sys

from .cli import main

sys.exit(main())
