"""`python -m papercut_compiler`: the same CLI as `papercut`."""

import sys

from .cli import run

sys.exit(run())
