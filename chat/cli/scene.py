"""`curiobot scene new | show | perceive`: make, inspect and perceive scene files.

OpenCV and rich are imported inside the handlers so that `curiobot --help`
stays fast.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from curiobot.chat.cli.args import seed
from curiobot.chat.errors import UsageError


def add_parser(subparsers: Any) -> None:
    p = subparsers.add_parser("scene", help="make, show and perceive scenes")
    p.set_defaults(run=lambda args: _missing(p))
    sub = p.add_subparsers(dest="scene_command", metavar="ACTION", parser_class=type(p))

    new = sub.add_parser("new", help="generate a seeded scene file")
    new.add_argument("--objects", type=int, required=True, metavar="N", help="number of objects")
    new.add_argument("--seed", type=seed, required=True, metavar="S", help="random seed")
    new.add_argument("--out", required=True, metavar="FILE.json", help="scene file to write")
    new.add_argument("--png", metavar="FILE.png", help="also write the rendered image")
    new.add_argument("--palette", choices=("default", "extended"), default="default")
    new.add_argument("--width", type=int, metavar="W", help="canvas width (with --height)")
    new.add_argument("--height", type=int, metavar="H", help="canvas height (with --width)")
    new.set_defaults(run=run_new)

    show = sub.add_parser("show", help="print a scene's objects, regions and relations")
    show.add_argument("scene", metavar="FILE.json|NAME", help="scene file or bundled scene name")
    show.add_argument("--png", metavar="FILE.png", help="also write an image of the scene")
    show.add_argument("--json", action="store_true", help="print JSON instead of tables")
    show.set_defaults(run=run_show)

    per = sub.add_parser("perceive", help="perceive an image into a perceived scene file")
    per.add_argument("image", metavar="IMAGE.png")
    per.add_argument("--out", required=True, metavar="FILE.json", help="perceived scene to write")
    per.set_defaults(run=run_perceive)


def _missing(parser: argparse.ArgumentParser) -> int:
    raise UsageError("scene needs an action: new, show or perceive (see curiobot scene --help)")


def run(args: argparse.Namespace) -> int:
    """Dispatch to the chosen action (the CLI calls the action's own handler)."""
    return int(args.run(args))


def run_new(args: argparse.Namespace) -> int:
    from curiobot.scenes.generator import scene_for_seed
    from curiobot.scenes.model import save_scene

    if (args.width is None) != (args.height is None):
        raise UsageError("give --width and --height together")
    _check_files(("--out", args.out, True), ("--png", args.png, True))
    scene = scene_for_seed(
        args.objects, args.seed, palette=args.palette, width=args.width, height=args.height
    )
    _write(lambda p: save_scene(scene, p), args.out)
    if args.png:
        from curiobot.scenes.render import render, write_png

        write_png(render(scene), args.png)
    print(f"wrote {args.out}: {len(scene.objects)} objects on {scene.width}x{scene.height}")
    return 0


def run_show(args: argparse.Namespace) -> int:
    _check_files(("SCENE", args.scene, False), ("--png", args.png, True))
    scene = _load(args.scene)
    if args.png:
        _write_png(scene, args.png)
    doc = describe(scene)
    if args.json:
        print(json.dumps(doc, indent=2))
    else:
        _print_tables(doc)
    return 0


def run_perceive(args: argparse.Namespace) -> int:
    from curiobot.scenes.model import save_scene
    from curiobot.scenes.perception import perceive_file

    _check_files(("IMAGE", args.image, False), ("--out", args.out, True))
    scene = perceive_file(args.image)
    _write(lambda p: save_scene(scene, p), args.out)
    colors = len({o.color_instance for o in scene.objects})
    shapes = len({o.shape_instance for o in scene.objects})
    print(
        f"wrote {args.out}: {len(scene.objects)} objects, "
        f"{colors} color instances, {shapes} shape instances"
    )
    return 0


def _check_files(*uses: tuple[str, str | None, bool]) -> None:
    """No output may overwrite the input or the other output; refused before any work."""
    from curiobot.chat.safeio import FileUse, check_distinct

    given = [FileUse(option, Path(path), written) for option, path, written in uses if path]
    check_distinct([u for u in given if u.written or u.path.exists()])


def _write(save: Any, path: str) -> None:
    from curiobot.scenes.model import SceneError

    try:
        save(path)
    except OSError as exc:
        raise SceneError(f"cannot write {path}: {exc.strerror or exc}") from None


def _load(name: str) -> Any:
    from curiobot.chat.session import load_scene_file
    from curiobot.scenes.bundled import BUNDLED, load_bundled

    if name in BUNDLED and not Path(name).exists():
        return load_bundled(name)
    return load_scene_file(name)


def describe(scene: Any) -> dict[str, Any]:
    """The JSON form of `scene show`: objects with their regions, and relation triples."""
    import numpy as np

    from curiobot.scenes.model import Scene
    from curiobot.scenes.relations import REGION_NAMES, region_of, relations_by_id

    truth = isinstance(scene, Scene)
    objects = []
    for o in scene.objects:
        region = region_of(o.x, o.y, scene.width, scene.height)
        item: dict[str, Any] = {"id": o.id, "x": round(o.x, 3), "y": round(o.y, 3)}
        if truth:
            item.update(color=o.color, shape=o.shape)
        else:
            item.update(color_instance=o.color_instance, shape_instance=o.shape_instance)
        item.update(region=region, region_name=REGION_NAMES[region])
        objects.append(item)
    ids = [o.id for o in scene.objects]
    xy = np.array([(o.x, o.y) for o in scene.objects], dtype=float).reshape(-1, 2)
    rels = [[a, rel, b] for a, rel, b in relations_by_id(ids, xy)]
    return {
        "kind": "truth" if truth else "perceived",
        "width": scene.width,
        "height": scene.height,
        "objects": objects,
        "relations": rels,
    }


def _print_tables(doc: dict[str, Any]) -> None:
    from rich.console import Console
    from rich.table import Table
    from rich.text import Text

    from curiobot.chat.sanitize import terminal_safe

    def cell(value: object) -> Text:
        # A scene file's names are shown, never obeyed: no escape codes, no rich markup.
        return Text(terminal_safe(str(value)))

    truth = doc["kind"] == "truth"
    names = {o["id"]: _name(o, truth) for o in doc["objects"]}
    by_subject: dict[int, list[str]] = {}
    for a, rel, b in doc["relations"]:
        by_subject.setdefault(a, []).append(f"{rel} {b} ({names[b]})")
    table = Table(
        title=f"{doc['kind']} scene, {doc['width']}x{doc['height']}, {len(doc['objects'])} objects"
    )
    table.add_column("id", justify="right")
    table.add_column("label" if truth else "instances")
    table.add_column("x", justify="right")
    table.add_column("y", justify="right")
    table.add_column("region")
    table.add_column("relations (this object is ...)")
    for o in doc["objects"]:
        table.add_row(
            str(o["id"]),
            cell(names[o["id"]]),
            f"{o['x']:.1f}",
            f"{o['y']:.1f}",
            cell(o["region_name"]),
            cell("; ".join(by_subject.get(o["id"], [])) or "-"),
        )
    # Piped output gets a wide console, so that a relation list is not wrapped to 80 columns.
    width = None if sys.stdout.isatty() else 160
    Console(file=sys.stdout, width=width).print(table)


def _name(o: dict[str, Any], truth: bool) -> str:
    if truth:
        return f"{o['color']} {o['shape']}"
    return f"color {o['color_instance']}, shape {o['shape_instance']}"


def _write_png(scene: Any, path: str) -> None:
    import cv2
    import numpy as np

    from curiobot.scenes.model import Scene
    from curiobot.scenes.render import annotate, render, write_png

    if isinstance(scene, Scene):
        write_png(render(scene), path)
        return
    # A perceived scene has no outlines: draw each object as a disc of its area and
    # measured color, labelled with its instances.
    image = np.full((scene.height, scene.width, 3), 255, dtype=np.uint8)
    items = []
    for o in scene.objects:
        lab = np.array([[o.color_value]], dtype=np.float32)
        bgr = cv2.cvtColor(lab, cv2.COLOR_Lab2BGR)[0, 0]
        color = tuple(round(float(v) * 255) for v in np.clip(bgr, 0, 1))
        radius = max(3, round(float(np.sqrt(max(o.area, 1.0) / np.pi))))
        cv2.circle(image, (round(o.x), round(o.y)), radius, color, -1, cv2.LINE_AA)
        items.append((o.x, o.y, f"c{o.color_instance}/s{o.shape_instance}"))
    write_png(annotate(image, items), path)
