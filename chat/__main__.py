"""`python -m curiobot.chat` runs the CLI."""

import sys

from curiobot.chat.cli import main

sys.exit(main())
