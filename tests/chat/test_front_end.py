"""A new front end is one renderer and one Human: here, a web page, stepped with no thread.

`HtmlPage` renders the display's views as HTML fragments and `Visitor` is a
person on the page, who answers each question the page shows (with the
simulated human's words, standing in for a browser's form). The test steps
the conversation itself, one `receive` per reply, as a web server would step
it once per request: nothing blocks, and no thread is started.
"""

from __future__ import annotations

import html
import threading
from pathlib import Path

from curiobot.chat.conversation import Conversation, Policy, Robot
from curiobot.chat.messages import Reply, RobotLine
from curiobot.chat.sim.oracle import Oracle, oracle_rng
from curiobot.chat.sim.readers import DEFAULT_PANEL
from curiobot.chat.ui.display import Display
from curiobot.chat.ui.views import HelpView, KnownView, SceneView, WhyView
from curiobot.core import Engine, KnowledgeBase
from curiobot.scenes.bundled import PAPER_KNOWS, load_bundled
from curiobot.scenes.perception import perceive
from curiobot.scenes.render import render


# --------------------------------------------------------------------------- the front end
class HtmlPage:
    """A renderer that writes HTML: the page a browser would show."""

    draws, closed = False, False

    def __init__(self) -> None:
        self.html: list[str] = []

    def _p(self, kind: str, text: str) -> None:
        self.html.append(f'<p class="{kind}">{html.escape(text)}</p>')

    def robot(self, line: RobotLine) -> None:
        self._p(line.kind, line.text)

    def reply(self, text: str) -> None:
        self._p("human", text)

    def notice(self, text: str) -> None:
        self._p("notice", text)

    def progress(self, percent: float, *, opening: bool = False, **counts: int) -> None:
        self.html.append(f'<progress max="100" value="{percent:.0f}"></progress>')

    def opening(self, scene: SceneView, listing: object) -> None:
        self.html.append(f"<h1>{html.escape(scene.title)}</h1>")

    def drawing(self, image: object, listing: object = None, marker: object = None,
                *, grid: bool = False) -> None:  # fmt: skip
        raise AssertionError("a page shows the picture as an <img>, never drawn here")

    def question_again(self, text: str) -> None:
        self._p("question-again", text)

    def known(self, view: KnownView) -> None:
        cells = "".join(f"<tr><td>{r.label}</td><td>{r.count}</td></tr>" for r in view.rows)
        self.html.append(f"<table><caption>{view.header}</caption>{cells}</table>")

    def why(self, view: WhyView) -> None:
        self.html.append("<ol>" + "".join(f"<li>{r.question}</li>" for r in view.rows) + "</ol>")

    def help(self, view: HelpView) -> None:
        self.html.append("<dl>" + "".join(f"<dt>{u}</dt><dd>{t}</dd>" for u, t in view.entries))

    def end(self) -> None:
        self.html.append("<hr>")


class Visitor:
    """A person on the page: reads the lines of one step, answers its question."""

    def __init__(self, oracle: Oracle) -> None:
        self.oracle, self.question = oracle, ""

    def answer(self, lines: list[RobotLine]) -> Reply:
        self.question = next((li.text for li in lines if li.kind == "question"), self.question)
        return Reply(self.oracle.answer(self.question).text)


# --------------------------------------------------------------------------- the test


def test_a_web_page_drives_a_whole_conversation_with_start_and_receive(tmp_path: Path) -> None:
    truth = load_bundled("scene12")
    image = render(truth)
    perceived = perceive(image)
    kb = KnowledgeBase.from_scene(perceived, knows=PAPER_KNOWS)
    page = HtmlPage()
    scene = SceneView(image, perceived, "bundled scene12", None, tmp_path / "known.png")
    display = Display(scene, page)
    conversation = Conversation(Robot(Engine(kb, "proposed", reading="human")), [display], Policy())
    display.bind(conversation)
    oracle = Oracle(truth, oracle_rng(0, len(truth.objects), "proposed"), panel=DEFAULT_PANEL)
    visitor = Visitor(oracle)
    threads = threading.active_count()

    display.start()
    lines = conversation.start()
    assert lines[0].kind == "known" and lines[-1].kind == "question"
    steps = 0
    while not conversation.done:
        reply = visitor.answer(lines)
        if steps == 1:  # a command mid-way: answered on the page, the question still stands
            assert conversation.receive(Reply("/known")) == []
            assert conversation.pending is not None
        lines = conversation.receive(reply)
        steps += 1
        assert steps < 10 * kb.m

    assert threading.active_count() == threads  # nothing ran in the background
    assert conversation.summary is not None and conversation.summary.complete
    page_html = "".join(page.html)
    assert page_html.startswith("<h1>bundled scene12: 12 objects</h1>")
    assert page_html.count('<p class="question">') == conversation.summary.questions
    assert '<p class="learned">Learned: ' in page_html
    assert "<table><caption>What I know" in page_html
    assert '<progress max="100" value="100">' in page_html and page_html.endswith("<hr>")
    assert (tmp_path / "known.png").exists()  # /known wrote its labeled picture
