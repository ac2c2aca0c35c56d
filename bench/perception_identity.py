"""Dump everything perception outputs for a fixed set of pictures, to compare two versions.

A speed change to perception must leave its output identical. This writes,
for each picture of the set, the full PerceivedScene (every object's centroid,
color value, shape descriptor, instances, area and `uncertain`, and the
notes; or the SceneError a refused picture gives) as JSON. Floats are written
with repr, so two dumps are byte-identical exactly when every value is.

The set: own renders of 12 and 30 objects, seeds 0..19; the 60-object
1920x1080 render; foreign pictures (tests/foreign) of every condition, seeds 0..4;
and the extra pictures of `extra_pictures`. With --wide, another 400 pictures:
own renders of 30 objects, seeds 40..79, and both foreign drawers' conditions
(but the large one), seeds 10..29.

    python bench/perception_identity.py OUT.json            # dump
    python bench/perception_identity.py OUT.json --against REF.json   # dump and compare
    python bench/perception_identity.py OUT.json --wide [--against REF.json]

To dump another version of the code, put it first on PYTHONPATH.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "foreign"))


def wide_pictures() -> Iterator[tuple[str, np.ndarray]]:
    """(name, BGR picture) of the wider set (`--wide`): more own renders, and both
    foreign drawers' conditions (but the large one), seeds 10..29."""
    import foreign_drawer
    import second_drawer

    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.render import render

    for seed in range(40, 80):
        yield f"own-30-{seed}", render(scene_for_seed(30, seed))
    for drawer, tag in ((foreign_drawer, "foreign"), (second_drawer, "second")):
        for condition in drawer.CONDITIONS:
            if condition == "large":
                continue
            for seed in range(10, 30):
                yield f"{tag}-{condition}-{seed}", drawer.draw(condition, seed).image


def pictures() -> Iterator[tuple[str, np.ndarray]]:
    """(name, BGR picture) of the fixed set, in a fixed order."""
    import foreign_drawer

    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.render import render

    for m in (12, 30):
        for seed in range(20):
            yield f"own-{m}-{seed}", render(scene_for_seed(m, seed))
    yield "own-60-hd", render(scene_for_seed(60, 0, width=1920, height=1080))
    for condition in foreign_drawer.CONDITIONS:
        for seed in range(5):
            yield f"foreign-{condition}-{seed}", foreign_drawer.draw(condition, seed).image
    yield from extra_pictures()


def extra_pictures() -> Iterator[tuple[str, np.ndarray]]:
    """Pictures for paths the set above visits rarely or never.

    Lit unevenly, noisy and compressed ones (the background field, ringing),
    blobs split at a neck and kept as one (`uncertain`), specks, a noise
    field, a grey and a transparent picture.
    """
    import cv2
    import foreign_drawer

    for condition in ("gradient", "noise", "jpeg", "gaps"):
        for seed in range(5, 10):
            yield f"foreign-{condition}-{seed}", foreign_drawer.draw(condition, seed).image
    neck = np.full((200, 300, 3), 255, np.uint8)
    for x in (80, 158):
        cv2.circle(neck, (x, 100), 39, (40, 40, 180), -1, cv2.LINE_AA)
    cv2.rectangle(neck, (200, 30), (260, 90), (40, 40, 180), -1)
    yield "neck", neck
    uncertain = np.full((200, 300, 3), 255, np.uint8)
    cv2.rectangle(uncertain, (60, 40), (140, 120), (40, 120, 40), -1)
    cv2.rectangle(uncertain, (141, 76), (221, 156), (40, 120, 40), -1)
    yield "uncertain", uncertain
    rng = np.random.default_rng(2)
    yield "noise-field", rng.integers(0, 256, (300, 400, 3), dtype=np.uint8)
    specks = np.full((600, 800, 3), 255, np.uint8)
    ys, xs = rng.integers(2, 598, 3000), rng.integers(2, 798, 3000)
    specks[ys, xs] = (20, 20, 20)
    yield "specks", specks
    some = foreign_drawer.draw("clean", 7).image
    yield "grey", cv2.cvtColor(some, cv2.COLOR_BGR2GRAY)
    rgba = cv2.cvtColor(some, cv2.COLOR_BGR2BGRA)
    rgba[:, : rgba.shape[1] // 3, 3] = 0
    yield "transparent", rgba


def dump(wide: bool = False) -> dict[str, object]:
    """Every picture's perceived scene, as plain JSON values (of the wider set if `wide`)."""
    from curiobot.scenes.model import SceneError
    from curiobot.scenes.perception import perceive

    out: dict[str, object] = {}
    for name, image in wide_pictures() if wide else pictures():
        try:
            scene = perceive(image)
        except SceneError as exc:
            out[name] = {"error": str(exc)}
            continue
        out[name] = {
            "size": [scene.width, scene.height],
            "notes": list(scene.notes),
            "objects": [
                {
                    "id": o.id,
                    "x": o.x,
                    "y": o.y,
                    "color_value": list(o.color_value),
                    "shape_descriptor": list(o.shape_descriptor),
                    "color_instance": o.color_instance,
                    "shape_instance": o.shape_instance,
                    "area": o.area,
                    "uncertain": o.uncertain,
                }
                for o in scene.objects
            ],
        }
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=Path, help="where to write the dump (JSON)")
    parser.add_argument("--against", type=Path, help="a reference dump to compare with")
    parser.add_argument(
        "--wide", action="store_true", help="the wider set: both foreign drawers, 400 pictures"
    )
    args = parser.parse_args()
    import curiobot.scenes.perception as perception

    result = dump(args.wide)
    text = json.dumps(result, indent=1, sort_keys=True) + "\n"
    args.out.write_text(text)
    objects = sum(len(v.get("objects", [])) for v in result.values())  # type: ignore[union-attr]
    print(f"{len(result)} pictures, {objects} objects ({perception.__file__}) -> {args.out}")
    if args.against is None:
        return
    ref = json.loads(args.against.read_text())
    if args.against.read_text() == text:
        print("identical to", args.against)
        return
    for name in ref.keys() | result.keys():
        if ref.get(name) != result.get(name):
            print("differs:", name)
    sys.exit(1)


if __name__ == "__main__":
    main()
