"""``python -m learner.cli``: the same as ``msl-learn``."""

import sys

from learner.cli import main

sys.exit(main())
