"""Sizes: the size classes a scene's objects fall into, from their areas.

Size is relative: a person calls an object "large" when it is clearly larger
than others in the same picture. So a scene's sizes are the clusters of its
objects' equivalent radii (sqrt(area / pi)), split only where two neighbouring
radii, in sorted order, differ by at least SIZE_GAP. One cluster is "medium"
(every object is about the same size), two are "small" and "large", and a
third between them is "medium"; beyond that the smaller gaps are not splits.

The same rule serves both sides: the robot applies it to the areas it
perceives from pixels, the simulated human to the true outlines. A gap of 25%
in radius is far above the error of a measured area (about 1%), so both sides
find the same clusters; where no such gap exists, every object is "medium".
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from curiobot.scenes.model import PerceivedScene, Scene

#: Size names by class code: the code of a size is its index here.
SIZE_NAMES: tuple[str, ...] = ("small", "medium", "large")
#: Neighbouring equivalent radii that differ by at least this ratio are different sizes.
SIZE_GAP = 1.25
#: The codes of k clusters, smallest first.
_CODES: dict[int, tuple[int, ...]] = {1: (1,), 2: (0, 2), 3: (0, 1, 2)}


def size_classes(areas: Sequence[float]) -> tuple[int, ...]:
    """The size class code (an index into SIZE_NAMES) of every area, in input order."""
    radii = np.sqrt(np.maximum(np.asarray(areas, dtype=float), 0.0) / math.pi)
    if len(radii) == 0:
        return ()
    if not (radii > 0).all():
        return (1,) * len(radii)  # no areas measured (an old perceived file): one size
    order = np.argsort(radii, kind="stable")
    ratios = radii[order][1:] / radii[order][:-1]
    # The (at most two) widest gaps that are wide enough split the sorted radii.
    wide = [int(k) for k in np.argsort(-ratios, kind="stable")[:2] if ratios[k] >= SIZE_GAP]
    cuts = sorted(wide)
    codes = _CODES[len(cuts) + 1]
    out = np.empty(len(radii), dtype=np.int64)
    cluster = 0
    for rank, j in enumerate(order):
        while cluster < len(cuts) and rank > cuts[cluster]:
            cluster += 1
        out[j] = codes[cluster]
    return tuple(int(c) for c in out)


def perceived_sizes(scene: PerceivedScene) -> tuple[int, ...]:
    """Size class codes of a perceived scene's objects, from the areas measured in pixels."""
    return size_classes([o.area for o in scene.objects])


def truth_sizes(scene: Scene) -> tuple[str, ...]:
    """Size names of a truth scene's objects, from the areas of their true outlines."""
    from curiobot.scenes.shapes import outline, polygon_area_centroid

    areas = [
        abs(polygon_area_centroid(outline(o.shape, o.scale, o.rotation, o.x, o.y))[0])
        for o in scene.objects
    ]
    return tuple(SIZE_NAMES[c] for c in size_classes(areas))
