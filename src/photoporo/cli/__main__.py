"""``python -m photoporo.cli``: the same as the ``photoporo`` command."""

import sys

from . import main

sys.exit(main())
