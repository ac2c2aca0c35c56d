"""Batch oracle mode: many scenes, a simulated human, strategies side by side.

The batch runner drives the same `Conversation` as the chat; only the human
differs (the simulated human of `curiobot.chat.sim`). This package adds what a
researcher needs around that loop: per-run results (`results`), aggregate
figures and paired tests (`stats`), the terminal table (`table`) and the
paper's figures (`plots`).
"""
