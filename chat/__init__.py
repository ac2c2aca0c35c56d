"""Chat: the conversation loop, the terminal UI, the CLI, transcripts and batch mode."""
