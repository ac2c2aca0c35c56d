"""One module per `curiobot` subcommand (see curiobot.chat.cli)."""
