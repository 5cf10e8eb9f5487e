"""``python -m photoporo``: the same as the ``photoporo`` command."""

import sys

from .cli import main

sys.exit(main())
