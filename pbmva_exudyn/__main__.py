"""``python -m pbmva_exudyn`` is the ``pbmva`` command."""

import sys

from .cli import main

sys.exit(main())
