"""Shape categories: the name a person would give a shape, decided from its descriptor.

Objects share a shape instance when they fall in the same category, whatever
their size, rotation, mirror image or proportions; proportions decide only
where they define the name (square or rectangle, circle or oval). The rules,
in the order they are tried (docs/perception.md gives the reasons for every
number):

- A shape with a hole (fill below MIN_FILL) has no category.
- Corners: the fewest k in 3..8 for which an enclosing k-gon adds at most
  CORNER_EXCESS of the convex hull's area, while the (k-1)-gon adds
  CORNER_JUMP times as much (a true corner makes the excess collapse; a round
  outline only lets it shrink gradually). Both allow for the outline's
  accuracy (OUTLINE_ERROR px, which matters for small shapes). None such: the
  hull is round.
- Convex shapes (no notch): round ones are circles, or ovals when elongated
  (elongation below ROUND_ELONGATION), if they are ellipses (ellipticity at
  least ELLIPSE_MIN) and their hull has no octagon's ripple; round ones far
  from an ellipse (below HEART_MAX), and loose "pentagons" as far from one,
  are hearts whose notch is below the resolution; 3 corners make a triangle, 5 a
  pentagon, 6 a hexagon, 8 an octagon; 4 corners make a square or rectangle
  (both pairs of sides parallel within PARALLEL_DEGREES, corners within
  RIGHT_DEGREES of square; a square when elongation is at least
  SQUARE_ELONGATION), a parallelogram (both pairs parallel, corners not
  square) or a trapezoid (one pair parallel).
- Notched shapes: five or more notches make a star (any number of points); four
  make a four-pointed star when the hull has 4 corners and is a 4-gon to
  within TIP_EXCESS (four sharp tips), else a cross (two corners per arm end,
  8; a thin cross's hull is nearly a 4-gon, but its flat arm ends leave
  more than TIP_EXCESS); two
  make an arrow when the hull has 4 or 5 corners (tip, barbs, tail); one
  makes a heart or a moon when the hull has curved sides (no k-gon of its
  corners fits within POLYGON_EXCESS): a moon when the notch takes a big bite
  (solidity below MOON_SOLIDITY), a heart otherwise.
- Anything else (an L, a 7-gon, a ring, two shapes the splitter kept as one)
  has no category; such shapes are grouped by likeness of their legacy
  features instead (see perception.same_shape).
"""

from __future__ import annotations

from curiobot.scenes.descriptor import CORNER_COUNTS, SHAPE_FEATURES

#: Below this coverage of its own outline a shape has holes: no category.
MIN_FILL = 0.9
#: A k-gon fits when it adds at most this fraction of the hull's area...
CORNER_EXCESS = 0.035
#: ...and the (k-1)-gon adds at least CORNER_JUMP times as much (a corner that
#: is cut off costs a lot; one more side on a round outline gains little)...
CORNER_JUMP = 2.5
#: ...where an excess below CORNER_FLOOR counts as CORNER_FLOOR.
CORNER_FLOOR = 0.004
#: Traced outlines are exact to about this many pixels (anti-aliasing rounds
#: corners, JPEG and noise move edges); small shapes get that much more slack.
OUTLINE_ERROR = 0.1
#: Round outlines at least this elliptical (1 = an ellipse) are circles or ovals...
ELLIPSE_MIN = 0.975
#: ...unless a near-round one's hull radius ripples at the 8th harmonic by this
#: much: half a regular octagon's 0.03 (a circle has none, measured ones stay
#: below 0.012; an elongated ellipse has every even harmonic, so only shapes of
#: elongation 0.8 or more are asked)...
OCTAGON_RIPPLE = 0.0135
#: ...and round, notch-free outlines below this are hearts whose notch is too
#: small to see (a heart is about 0.92; a pentagon, the nearest polygon, 0.97).
HEART_MAX = 0.955
#: Round shapes less elongated than this (minor/major axis) are circles.
ROUND_ELONGATION = 0.85
#: Four-cornered shapes at least this elongated are squares (else rectangles).
SQUARE_ELONGATION = 0.85
#: Opposite sides parallel to within this many degrees count as parallel.
PARALLEL_DEGREES = 8.0
#: Corners within this many degrees of 90 count as square corners.
RIGHT_DEGREES = 8.0
#: A hull is a straight-sided polygon when the k-gon of its corners adds at most
#: this (an L has a pentagon hull; a heart's lobes leave 0.04 for its 5-gon).
POLYGON_EXCESS = 0.008
#: A one-notch round shape is a moon when its area is below this share of its hull.
MOON_SOLIDITY = 0.8
#: A four-notch shape whose hull's 4-gon adds at most this is a four-pointed
#: star: sharp tips leave at most 0.0024 even at 20 px, while a plus sign's flat
#: arm ends leave 0.009 or more once they are 3 px wide (measured at 28-80 px:
#: 0.009-0.019 for arms 0.12 of the span wide, 0.017-0.032 for 0.16; arms of
#: 2.6 px, 0.006-0.011).
TIP_EXCESS = 0.006

_INDEX = {name: i for i, name in enumerate(SHAPE_FEATURES)}
_CONVEX = {3: "triangle", 5: "pentagon", 6: "hexagon", 8: "octagon"}


def _blur(desc: tuple[float, ...]) -> float:
    """What an outline error of OUTLINE_ERROR px all along the hull adds to an excess."""
    return OUTLINE_ERROR * desc[_INDEX["perimeter"]] / max(desc[_INDEX["size"]], 1e-9)


def corners(desc: tuple[float, ...]) -> int:
    """Corners of the convex hull (3..8), or 0 when it is round (see the module docstring)."""
    slack = _blur(desc)
    previous = float("inf")
    for k in CORNER_COUNTS:
        e = desc[_INDEX[f"excess{k}"]]
        if e <= CORNER_EXCESS + slack and previous >= CORNER_JUMP * max(e, CORNER_FLOOR):
            return k
        previous = e
    return 0


def _polygonal(desc: tuple[float, ...]) -> bool:
    """Whether the hull is a polygon with straight sides: its corners' k-gon fits it closely."""
    k = corners(desc)
    return k > 0 and desc[_INDEX[f"excess{k}"]] <= POLYGON_EXCESS + _blur(desc) / 2


def category(desc: tuple[float, ...]) -> str | None:
    """The category of a full descriptor (SHAPE_FEATURES), or None if it has none."""
    if len(desc) != len(SHAPE_FEATURES):
        return None
    f = _INDEX
    if desc[f["fill"]] < MIN_FILL:
        return None
    notches = round(desc[f["concavities"]])
    k = corners(desc)
    elongation = desc[f["elongation"]]
    ellipticity = desc[f["ellipticity"]]
    if notches == 0:
        if k == 0:
            if ellipticity >= ELLIPSE_MIN:
                if elongation >= 0.8 and desc[f["harmonic8"]] >= OCTAGON_RIPPLE:
                    return "octagon"  # corners too blunt for the k-gon fit
                return "circle" if elongation >= ROUND_ELONGATION else "oval"
            return "heart" if ellipticity < HEART_MAX else None
        if k == 5 and ellipticity < HEART_MAX and not _polygonal(desc):
            # Any pentagon, regular or stretched, has an ellipticity of 0.97 (it
            # is affine invariant): this is a small heart whose lobes and tip
            # read as five loose corners.
            return "heart"
        if k == 4:
            return _quadrilateral(desc)
        return _CONVEX.get(k)
    if notches >= 5:
        return "star"
    if notches == 4:
        # Two corners per arm end make 8; short arm ends blur into fewer. Four
        # sharp tips are a four-pointed star.
        return "star" if k == 4 and desc[f["excess4"]] <= TIP_EXCESS else "cross"
    if notches == 2:
        return "arrow" if k in (4, 5) else None
    if notches == 1:
        if desc[f["solidity"]] < MOON_SOLIDITY:
            return "moon" if not _polygonal(desc) else None
        return "heart" if not _polygonal(desc) else None
    return None


def _quadrilateral(desc: tuple[float, ...]) -> str | None:
    f = _INDEX
    best, worst = desc[f["parallel_min"]], desc[f["parallel_max"]]
    if worst <= PARALLEL_DEGREES:
        if desc[f["corner_skew"]] <= RIGHT_DEGREES:
            return "square" if desc[f["elongation"]] >= SQUARE_ELONGATION else "rectangle"
        return "parallelogram"
    if best <= PARALLEL_DEGREES:
        return "trapezoid"
    return None
