"""Chat: the steppable conversation and its uses.

The conversation is at the top (conversation, messages, commands, phrases,
session, transcripts and the files a session keeps); its uses have rooms of
their own: ui/ (the terminal), sim/ (the simulated human), batch/
(experiments) and cli/ (the `curiobot` subcommands).
"""
