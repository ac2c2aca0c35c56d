"""What the person sees: the display observer of a conversation, and its commands.

One `Display` serves every screen: it decides what to show and when (the
scene at the start, each robot line, the knowledge bar after every change,
the answers to /help, /scene, /known and /why) and hands the content, as
views (chat.ui.views), to a renderer (chat.ui.render): `RichDisplay` in a
terminal, `PlainDisplay` in a pipe, another one for another front end.

The display prints; the conversation does not. Command answers that are
robot speech go back through `conversation.say`, so a piped user and a
transcript see them like any other line.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.commands import Command
from curiobot.chat.conversation import QuietObserver
from curiobot.chat.messages import Pointing
from curiobot.chat.ui import text as ui_text
from curiobot.chat.ui import views

if TYPE_CHECKING:
    import numpy as np

    from curiobot.chat.conversation import Conversation
    from curiobot.chat.messages import Reply, RobotLine, Summary
    from curiobot.chat.ui.render import Renderer
    from curiobot.chat.ui.views import SceneView


class Display(QuietObserver):
    """Shows a conversation to the person, through a renderer."""

    def __init__(
        self,
        view: SceneView,
        renderer: Renderer,
        *,
        study: bool = False,
        echo_replies: bool = False,
    ) -> None:
        self.view = view
        self.renderer = renderer
        self.study = study
        #: Show replies the person did not type (the --oracle demo).
        self.echo_replies = echo_replies
        self._conversation: Conversation | None = None

    @property
    def output_closed(self) -> bool:
        """Whether the output's reader has gone (nothing more is written)."""
        return self.renderer.closed

    def bind(self, conversation: Conversation) -> None:
        """Attach the conversation (for --point, which needs the pending target)."""
        self._conversation = conversation

    def notice(self, text: str) -> None:
        """A line from the interface itself (not robot speech), e.g. a refused reply."""
        self.renderer.notice(text)

    def start(self) -> None:
        """Before the first question: the scene, its PNG, how to get help."""
        self.renderer.opening(self.view, self._listing())

    def _listing(self, marked: int | None = None) -> views.ListingView:
        """The scene as text, with what the robot knows now (for screens without color)."""
        conversation = self._conversation
        if conversation is None:
            raise RuntimeError("the display is not bound to a conversation")
        return views.listing_view(conversation.engine.kb, self.view.perceived, marked=marked)

    # ---- observer events

    def on_line(self, line: RobotLine) -> None:
        if line.kind == "learned_list" and self._conversation is not None:
            self._final_picture(self._conversation)
        if line.kind == "question" and self.view.point:
            self._point_at_target()
        self.renderer.robot(line)
        if line.kind == "known" and self._conversation is not None:
            kb = self._conversation.engine.kb
            self.renderer.progress(kb.percent, opening=True, labeled=kb.ls_count(), objects=kb.m)
        if line.kind == "point" and isinstance(line.view, Pointing):
            self._show_pointing(line.view.target)
            if line.view.why == "asked" and self._conversation is not None:
                self._question_again(self._conversation)  # the picture pushed it up

    def on_reply(self, reply: Reply) -> None:
        if self.echo_replies:  # else the person's own typing is on screen already
            self.renderer.reply(reply.text)

    def on_knowledge(self, conversation: Conversation) -> None:
        kb = conversation.engine.kb
        self.renderer.progress(kb.percent, labeled=kb.ls_count(), objects=kb.m)

    def on_end(self, conversation: Conversation, summary: Summary) -> None:
        self.renderer.end()

    def _final_picture(self, conversation: Conversation) -> None:
        """The final labeled picture: a session that ends complete leaves no time for /known."""
        from curiobot.scenes.render import annotate

        kb = conversation.engine.kb
        if views.captions(kb, self.view.perceived):
            picture = annotate(self.view.picture(), views.captions(kb, self.view.perceived))
            path = self._write_png(self.view.known_png, picture)
            if path is not None:
                self.notice(ui_text.line("final_image", path=path))
                if self.view.temporary:
                    self.notice(ui_text.line("scene_temporary", folder=path.parent))

    def _question_again(self, conversation: Conversation) -> None:
        """After a command's answer (a table, a list), the question it pushed up."""
        pending = conversation.pending
        if pending is not None:
            self.renderer.question_again(pending.query.text)

    # ---- commands

    def commands(self) -> Sequence[Command]:
        return (
            Command("help", self._help),
            Command("scene", self._scene),
            Command("known", self._known),
            Command("why", self._why),
        )

    def _help(self, conversation: Conversation, argument: str) -> None:
        self.renderer.help(views.help_view(conversation.commands, study=self.study))
        self._question_again(conversation)

    def _scene(self, conversation: Conversation, argument: str) -> None:
        if self.renderer.draws:
            self.renderer.drawing(self.view.image, self._listing(), grid=self.view.grid)
            if self.view.png is not None:
                self.notice(ui_text.line("scene_image", path=self.view.png))
            return
        path = self.view.png
        if path is None:
            path = self._write_png(self.view.known_png.with_name("scene.png"), self.view.image)
        if path is None:
            self.notice(ui_text.line("scene_no_image"))
        else:
            self.notice(ui_text.line("scene_not_drawn", path=path))

    def _known(self, conversation: Conversation, argument: str) -> None:
        kb = conversation.engine.kb
        view = views.known_view(kb, self.view.perceived)
        self.renderer.known(view)
        if not view.rows:
            self.notice(ui_text.line("known_none"))
        from curiobot.scenes.render import annotate

        picture = annotate(self.view.picture(), views.captions(kb, self.view.perceived))
        path = self._write_png(self.view.known_png, picture)
        if path is not None:
            self.notice(ui_text.line("known_image", path=path))
        self._question_again(conversation)

    def _why(self, conversation: Conversation, argument: str) -> None:
        if self.study:
            conversation.say("info", ui_text.line("why_study"))
            return
        selection = conversation.last_selection
        if selection is None:
            conversation.say("info", ui_text.line("why_none"))
            return
        self.renderer.why(views.why_view(selection))
        target = selection.query.target
        kb = conversation.engine.kb
        self.notice(views.describe_target(kb, self.view.perceived, target))
        if conversation.pending is not None:
            self.notice(ui_text.line("why_point"))
        self._question_again(conversation)

    # ---- pictures

    def _write_png(self, path: Path, image: np.ndarray) -> Path | None:
        from curiobot.scenes.model import SceneError
        from curiobot.scenes.render import write_png

        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_png(image, path)
        except (OSError, SceneError) as exc:
            self.notice(ui_text.line("known_image_failed", path=path, reason=exc))
            return None
        return path

    def _show_pointing(self, target: int) -> None:
        """The robot points: the scene with a marker on `target`, drawn and written."""
        picture = self.view.picture(marked=target)
        if self.renderer.draws:
            marker = self.view.centroid(target)
            listing = self._listing(marked=target)
            self.renderer.drawing(self.view.image, listing, marker, grid=self.view.grid)
        path = self.view.pointed_png or self.view.known_png.with_name("pointed.png")
        if self._write_png(path, picture) is not None:
            self.notice(ui_text.line("pointed_image", path=path))

    def _point_at_target(self) -> None:
        conversation = self._conversation
        if conversation is None or conversation.last_selection is None or self.view.png is None:
            return
        from curiobot.scenes.render import mark

        x, y, r = self.view.centroid(conversation.last_selection.query.target)
        self._write_png(self.view.png, mark(self.view.picture(), x, y, r))
