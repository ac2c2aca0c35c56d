"""The simulated human: an oracle that knows the truth scene, its readers, and its speaker.

`oracle` reads a question's text against ground truth and replies as a person
would; `readers` are the person models it reads context with; `human` makes
it a speaker of the conversation, for batch mode and the chat's --oracle demo.
None of it reads core's numbers: it is a second, separate implementation of
the semantics, so that a bug in core shows up as a disagreement.
"""
