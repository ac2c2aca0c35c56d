"""The study kit: user studies with `curiobot chat --study` and their analysis.

- `chat.study.log`: the study rows of the event log (session start and end)
  and the log's documented schema (docs/event-log.md);
- `chat.study.session`: what a study session adds to a chat: the
  participant and condition, the intro (instructions or consent) shown and
  acknowledged before the first question, one log file per session;
- `chat.study.sessions`: reading a folder of study logs back as sessions;
- `chat.study.export`: the per-question and per-session CSV files;
- `chat.study.compare` and `chat.study.plots`: per-condition comparisons
  with the batch's statistics (chat.batch.stats), and their figure.

The CLI is chat/cli/study.py (`curiobot study export|report`) and the
--study options of chat/cli/chat.py.
"""
