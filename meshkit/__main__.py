"""``python -m meshkit`` runs the ``meshkit`` command (same subcommands, options, exit codes)."""

import sys

from meshkit_cli.main import main

if __name__ == "__main__":
    sys.exit(main())
