"""`python -m curiobot`: the `curiobot` command, for when the script is not on the PATH."""

import sys

from curiobot.chat.cli import main

if __name__ == "__main__":
    sys.exit(main())
