"""The terminal front end: what a person at a keyboard (or a pipe) sees and types.

`display` is the observer that shows a conversation, through a renderer
(`render`: rich in a terminal, plain lines in a pipe) of the content in
`views`; `humans` are the keyboard and pipe speakers; `text` is the
interface's wording. Another front end (a web page) reuses the views and the
conversation, and brings its own renderer and Human.
"""
