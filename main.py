"""DDMDAC sandbox command line: ``python main.py [COMMAND] ...`` (``--help`` lists the commands).

With no command it plays the default scenario with the default policy.
"""

from __future__ import annotations

import sys

from sandbox.cli import main

if __name__ == "__main__":
    sys.exit(main())
