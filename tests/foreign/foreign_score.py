"""Scoring perception against the foreign drawer's truth: is a picture perfect?"""

from __future__ import annotations

import itertools

import numpy as np
from foreign_drawer import Picture
from scipy.optimize import linear_sum_assignment

from curiobot.scenes.model import PerceivedScene, SceneError
from curiobot.scenes.perception import perceive

#: A perceived centroid matches a drawn object within this fraction of its size (or 3 px).
MATCH_FRACTION = 0.2


def problems(picture: Picture, seen: PerceivedScene) -> list[str]:
    """What is wrong in a perceived picture: [] when it is perfect.

    Perfect means every drawn object is found (its centroid within
    MATCH_FRACTION of its size), nothing extra is, and objects share a color
    (shape) instance exactly when they are drawn in the same color (class).
    """
    truth = picture.objects
    out: list[str] = []
    p = np.array([(o.x, o.y) for o in seen.objects]).reshape(-1, 2)
    t = np.array([(o.x, o.y) for o in truth]).reshape(-1, 2)
    d = np.hypot(p[:, None, 0] - t[None, :, 0], p[:, None, 1] - t[None, :, 1])
    rows, cols = linear_sum_assignment(d) if len(p) and len(t) else ([], [])
    pairs = [
        (int(i), int(j))
        for i, j in zip(rows, cols, strict=True)
        if d[i, j] <= max(3.0, MATCH_FRACTION * truth[j].size)
    ]
    matched_t = {j for _, j in pairs}
    matched_p = {i for i, _ in pairs}
    for j, o in enumerate(truth):
        if j not in matched_t:
            out.append(f"missed {o.color} {o.shape} ({o.size:.0f} px) at ({o.x:.0f}, {o.y:.0f})")
    for i, o in enumerate(seen.objects):
        if i not in matched_p:
            out.append(f"extra object at ({o.x:.0f}, {o.y:.0f})")
    for (ia, ja), (ib, jb) in itertools.combinations(pairs, 2):
        a, b = seen.objects[ia], seen.objects[ib]
        ta, tb = truth[ja], truth[jb]
        if (a.color_instance == b.color_instance) != (ta.color == tb.color):
            out.append(f"color instances of {ta.color} {ta.shape} / {tb.color} {tb.shape}")
        if (a.shape_instance == b.shape_instance) != (ta.shape == tb.shape):
            out.append(
                f"shape instances of {ta.shape} ({ta.size:.0f} px) / {tb.shape} ({tb.size:.0f} px)"
            )
    return out


def judge(picture: Picture) -> list[str]:
    """Perceive a picture and score it; a refusal counts as a problem."""
    try:
        seen = perceive(picture.image)
    except SceneError as exc:
        return [f"refused: {exc}"]
    return problems(picture, seen)
