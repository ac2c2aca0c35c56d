"""What a front end shows, as plain data: views of the scene, the knowledge and the choice.

A view holds the content of one thing on screen (the /known table, the /why
ranking, the /help list, the captions written on the labeled picture) and
nothing about how it looks. A renderer (chat.ui.render) turns it into rich
tables in a terminal or plain lines in a pipe; a web page would turn it into
HTML. Building a view needs the knowledge base or the selection, never a
console.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from curiobot.chat.ui import text as ui_text

if TYPE_CHECKING:
    import numpy as np

    from curiobot.chat.commands import Commands
    from curiobot.core.knowledge import KnowledgeBase
    from curiobot.core.strategies import Selection
    from curiobot.scenes.model import PerceivedScene

#: Top candidates /why shows.
WHY_TOP = 5


@dataclass(frozen=True, slots=True)
class SceneView:
    """The scene as the display shows it: pixels, what perception found, where PNGs go."""

    image: np.ndarray
    perceived: PerceivedScene
    source: str
    #: The scene PNG, written at start in a terminal (or when --png is given).
    png: Path | None
    #: Where /known writes its labeled picture.
    known_png: Path
    #: --point: outline the object asked about in the scene PNG.
    point: bool = False
    #: Draw the 3 x 3 grid of the region questions on the pictures.
    grid: bool = True
    #: Where the robot's pointing writes its marked picture.
    pointed_png: Path | None = None
    #: The pictures are in the session's temporary folder, removed at exit.
    temporary: bool = False

    def picture(self, marked: int | None = None) -> np.ndarray:
        """The scene as the person is shown it: the region grid, and the marker if any."""
        from curiobot.scenes.render import grid, mark

        image = grid(self.image) if self.grid else self.image
        if marked is not None:
            x, y, r = self.centroid(marked)
            image = mark(image, x, y, r)
        return image

    @property
    def title(self) -> str:
        return ui_text.line("scene_title", source=self.source, objects=len(self.perceived.objects))

    @property
    def picture_line(self) -> str | None:
        """Where the scene's picture is, if it was written."""
        if self.png is None:
            return None
        key = "scene_image_point" if self.point else "scene_image"
        return ui_text.line(key, path=self.png)

    def centroid(self, object_id: int) -> tuple[float, float, float]:
        """x, y and a ring radius that clears the object, for --point."""
        for o in self.perceived.objects:
            if o.id == object_id:
                radius = math.sqrt(max(o.area, 1.0) / math.pi) * 1.6 + 4
                return o.x, o.y, radius
        raise KeyError(object_id)


@dataclass(frozen=True, slots=True)
class ListedObject:
    """One row of the scene as text (NO_COLOR, --no-color): what a drawing would show."""

    number: int
    region: str
    color: str
    shape: str
    #: The robot's label for the object, if it has one.
    label: str | None
    #: The object the robot points at.
    marked: bool


@dataclass(frozen=True, slots=True)
class ListingView:
    """The scene as a text listing, for screens without color."""

    header: str
    rows: tuple[ListedObject, ...]


def region_name(perceived: PerceivedScene, x: float, y: float) -> str:
    from curiobot.scenes.relations import REGION_NAMES, region_of

    return REGION_NAMES[region_of(x, y, perceived.width, perceived.height)]


def listing_view(
    kb: KnowledgeBase, perceived: PerceivedScene, *, marked: int | None = None
) -> ListingView:
    """Every object in reading order (top to bottom, left to right by grid cell),
    with its region and the color and shape the robot knows ("?" for the rest)."""
    unknown = ui_text.line("listing_unknown")
    from curiobot.scenes.relations import region_of

    def order(o: object) -> tuple[int, float, float]:
        return (region_of(o.x, o.y, perceived.width, perceived.height), o.y, o.x)  # type: ignore[attr-defined]

    rows = []
    for number, o in enumerate(sorted(perceived.objects, key=order), 1):
        names = {f.name: kb.feature_label(o.id, f.name) for f in kb.features}
        rows.append(
            ListedObject(
                number=number,
                region=region_name(perceived, o.x, o.y),
                color=names.get("color") or unknown,
                shape=names.get("shape") or unknown,
                label=kb.label_of(o.id),
                marked=o.id == marked,
            )
        )
    header = ui_text.line("listing_header", objects=len(rows))
    return ListingView(header, tuple(rows))


def describe_target(kb: KnowledgeBase, perceived: PerceivedScene, object_id: int) -> str:
    """The object a question means, in words: where it is and what the robot knows of it."""
    o = next(p for p in perceived.objects if p.id == object_id)
    where = region_name(perceived, o.x, o.y)
    label = kb.label_of(object_id)
    if label is not None:
        what = ui_text.line("target_labeled", label=label)
    else:
        known = [v for f in kb.features if (v := kb.feature_label(object_id, f.name))]
        what = (
            ui_text.line("target_partly", known=" ".join(known))
            if known
            else ui_text.line("target_unknown")
        )
    return ui_text.line("target", what=what, where=where)


@dataclass(frozen=True, slots=True)
class KnownLabel:
    """A row of /known: a label, what it names, how many objects of this scene carry it."""

    label: str
    kind: str
    count: int


@dataclass(frozen=True, slots=True)
class KnownView:
    """/known: what the robot knows, and the objects of this scene it labels."""

    header: str
    rows: tuple[KnownLabel, ...]


def known_rows(kb: KnowledgeBase, perceived: PerceivedScene) -> list[KnownLabel]:
    """Every label the robot knows, with the objects of this scene it labels.

    Feature labels are counted per feature; object labels (composed or given)
    per object. A label learned in another scene that fits nothing here shows
    with a count of 0, so that the person sees it is remembered.
    """
    ids = [o.id for o in perceived.objects]
    rows: list[KnownLabel] = []
    seen: set[str] = set()
    for feature in (f.name for f in kb.features):
        counts: dict[str, int] = {}
        for i in ids:
            label = kb.feature_label(i, feature)
            if label is not None:
                counts[label] = counts.get(label, 0) + 1
        for label in sorted(counts):
            rows.append(KnownLabel(label, feature, counts[label]))
            seen.add(label)
    objects: dict[str, int] = {}
    for i in ids:
        label = kb.label_of(i)
        if label is not None:
            objects[label] = objects.get(label, 0) + 1
    for label in sorted(objects):
        rows.append(KnownLabel(label, "object", objects[label]))
        seen.add(label)
    remembered = kb.memory()
    kinds = {m.label: m.feature for m in remembered.models}
    kinds |= {o.label: "object" for o in remembered.objects}
    preknown = {label for f in kb.features for label in f.preknown}
    for label in sorted(set(kb.known_labels()) - seen - preknown):
        rows.append(KnownLabel(label, kinds.get(label, "label"), 0))
    return rows


def known_view(kb: KnowledgeBase, perceived: PerceivedScene) -> KnownView:
    labeled = sum(1 for o in perceived.objects if kb.label_of(o.id) is not None)
    header = ui_text.line(
        "known_header",
        percent=f"{kb.percent:.0f}%",
        labeled=labeled,
        objects=len(perceived.objects),
    )
    return KnownView(header, tuple(known_rows(kb, perceived)))


def object_caption(kb: KnowledgeBase, object_id: int) -> str | None:
    """What the robot would write on an object: its label, or the features it knows."""
    label = kb.label_of(object_id)
    if label is not None:
        return label
    parts = [kb.feature_label(object_id, f.name) for f in kb.features]
    if not any(parts):
        return None
    return " ".join(p if p is not None else "?" for p in parts)


def captions(kb: KnowledgeBase, perceived: PerceivedScene) -> list[tuple[float, float, str]]:
    """(x, y, caption) of every object the robot can write something on."""
    out = []
    for o in perceived.objects:
        caption = object_caption(kb, o.id)
        if caption is not None:
            out.append((o.x, o.y, caption))
    return out


def fmt_score(value: float) -> str:
    """Scores in /why: enough digits to tell close candidates apart."""
    if value == 0:
        return "0"
    return f"{value:.4g}"


@dataclass(frozen=True, slots=True)
class WhyRow:
    """One candidate of /why, its scores already formatted."""

    rank: int
    question: str
    beta: str
    gamma: str
    alpha: str
    delta: str
    x: str
    chosen: bool


@dataclass(frozen=True, slots=True)
class WhyView:
    """/why: the top of the ranking the last question was chosen from."""

    header: str
    rows: tuple[WhyRow, ...]
    legend: str


def why_view(selection: Selection) -> WhyView:
    ranking = list(selection.ranking)[:WHY_TOP]
    rows = tuple(
        WhyRow(
            rank=rank,
            question=s.query.text,
            beta=fmt_score(s.beta),
            gamma=fmt_score(s.gamma),
            alpha=str(s.alpha),
            delta=fmt_score(s.delta),
            x=str(s.x),
            chosen=s.query == selection.query,
        )
        for rank, s in enumerate(ranking, 1)
    )
    return WhyView(ui_text.line("why_header", n=len(ranking)), rows, ui_text.line("why_legend"))


@dataclass(frozen=True, slots=True)
class HelpView:
    """/help: the commands of this conversation, in order, with one line each."""

    header: str
    entries: tuple[tuple[str, str], ...]
    footer: str


def help_view(commands: Commands, *, study: bool) -> HelpView:
    entries = tuple((c.wording.usage, c.wording.text) for c in commands.listed(study=study))
    return HelpView(ui_text.line("help_header"), entries, ui_text.line("help_footer"))
