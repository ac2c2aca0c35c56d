"""The project's one JSON reader: bounded decoding, and typed access that names the key.

Every JSON input of curiobot (scene files, knowledge files, results.json,
runs.jsonl, provenance.json, the study logs) is decoded by `decode_json`, after
`read_json` (or `scenes.files.read_bounded`) has read the file. It lives in
scenes/ because scenes imports nothing of ours and every layer may import
scenes: the scene loader, core's knowledge format and chat's batch and study
readers share one decoder without breaking the layer rule, and no layer has
to decode for another.

The limits hold for every input, whatever the caller's format:

- the file must be a regular file of at most the caller's size limit
  (`read_bounded`: a FIFO or /dev/zero is refused unread);
- nesting at most `MAX_DEPTH` deep, checked on the text before it is parsed
  (the parser recurses once per level);
- no number with more than `MAX_DIGITS` digits in a row: a 401-digit integer
  is valid JSON, but it overflows every float conversion downstream;
- no NaN, Infinity or -Infinity, and no number so large that it reads as
  infinite (1e999), unless the caller's format allows them.

Breaking a limit, or invalid JSON, is a `JsonError` with a one-line message
and no path: each layer prefixes its file and raises its own error type.

`Fields` reads a decoded object with types checked: a wrong type is a
`JsonError` naming the key as a path ("runs[3].scene_seed must be a whole
number, got "abc"").
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from curiobot.scenes.files import read_bounded

#: No curiobot format nests more than six levels; 64 leaves room and stays far
#: from the parser's recursion limit.
MAX_DEPTH = 64
#: A number's longest run of digits. Seeds reach 20 digits (2**64); 40 is far
#: more than any value curiobot writes, and every float conversion still works.
MAX_DIGITS = 40

#: A JSON string, with escapes (the unrolled loop is linear and fast).
_STRING = re.compile(r'"[^"\\]*(?:\\.[^"\\]*)*"', re.DOTALL)
#: Digits all read "0", so that a run too long is one substring search (a regex is 10x slower).
_ZEROS = str.maketrans("123456789", "000000000")
#: An exponent of three digits or more (after _ZEROS): the one way a short number overflows.
_BIG_EXPONENT = re.compile(r"[eE][-+]?000")
_BRACKETS = str.maketrans("", "", "".join(chr(c) for c in range(128) if chr(c) not in "[]{}"))


class JsonError(ValueError):
    """A document that is not JSON, breaks a limit, or holds a wrong type; one line."""


def decode_json(data: bytes | str, *, allow_constants: bool = False, what: str = "") -> Any:
    """The JSON value `data` holds, within the limits of the module docstring.

    `allow_constants` lets NaN, Infinity and -Infinity through, for a format
    that writes them; without it they are a JsonError, as is a number that
    overflows to infinity. `what` ("a knowledge file") words the depth error.
    """
    deep = (
        f"JSON nested too deeply{' to be ' + what if what else ''} (more than {MAX_DEPTH} levels)"
    )
    if isinstance(data, bytes):
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            raise JsonError("not UTF-8 text") from None
    else:
        text = data
    big_exponent = _check_shape(text, deep)
    try:
        return json.loads(
            text,
            parse_constant=_allowed_constant if allow_constants else _constant,
            # float() is the fast path; the check only where a number may overflow.
            parse_float=_float if big_exponent and not allow_constants else float,
        )
    except JsonError:
        raise
    except json.JSONDecodeError as exc:
        raise JsonError(f"not valid JSON (line {exc.lineno}: {exc.msg})") from None
    except RecursionError:  # unbalanced brackets escape _check_shape's count
        raise JsonError(deep) from None
    except ValueError as exc:  # int() on more digits than Python converts
        raise JsonError(f"not valid JSON ({exc})") from None


def read_json(
    path: str | Path, limit: int, *, allow_constants: bool = False, what: str = ""
) -> Any:
    """Read (see `scenes.files.read_bounded`) and decode a JSON file.

    FileNotFoundError, FileRefused and other OSErrors pass through for the
    caller to word; a bad document is a JsonError.
    """
    return decode_json(read_bounded(path, limit), allow_constants=allow_constants, what=what)


def _check_shape(text: str, deep: str) -> bool:
    """Refuse nesting deeper than MAX_DEPTH and over-long numbers, before parsing.

    Strings are blanked first, so brackets and digits inside them do not count.
    The depth is found by removing innermost bracket pairs once per level: at
    most MAX_DEPTH passes of str.replace over the brackets alone. Returns
    whether a number has an exponent that may overflow a float.
    """
    bare = _STRING.sub('""', text) if '"' in text else text
    zeros = bare.translate(_ZEROS)
    if "0" * (MAX_DIGITS + 1) in zeros:
        raise JsonError(f"a number has more than {MAX_DIGITS} digits")
    brackets = bare.translate(_BRACKETS)
    for _ in range(MAX_DEPTH):
        if not brackets:
            break
        shorter = brackets.replace("[]", "").replace("{}", "")
        if shorter == brackets:
            break  # unbalanced: the parser says where
        brackets = shorter
    else:
        if brackets and brackets.replace("[]", "").replace("{}", "") != brackets:
            raise JsonError(deep)
    return _BIG_EXPONENT.search(zeros) is not None


def _constant(name: str) -> float:
    raise JsonError(f"{name} is not a number this file may hold")


def _allowed_constant(name: str) -> float:
    return float(name)


def _float(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise JsonError(f"the number {text[:20]} is too large")
    return value


# --------------------------------------------------------------------------- typed access

_MISSING: Any = object()


def shown(value: Any, width: int = 40) -> str:
    """A value as a message quotes it: its JSON, cut to `width` characters."""
    try:
        text = json.dumps(value, ensure_ascii=True, allow_nan=True)
    except (TypeError, ValueError, RecursionError):
        text = type(value).__name__
    return text if len(text) <= width else text[: width - 3] + "..."


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true or false"
    if isinstance(value, int | float):
        return "a number"
    if isinstance(value, str):
        return "text"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, Mapping):
        return "an object"
    return type(value).__name__


def _wrong(where: str, wanted: str, value: Any) -> JsonError:
    return JsonError(f"{where} must be {wanted}, got {shown(value)}")


def as_int(
    value: Any, where: str, *, minimum: int | None = None, maximum: int | None = None
) -> int:
    """`value` if it is a whole number (not true or false) within the bounds."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise _wrong(where, "a whole number", value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise _wrong(where, _range("a whole number", minimum, maximum), value)
    return value


def as_number(
    value: Any, where: str, *, minimum: float | None = None, maximum: float | None = None
) -> float:
    """`value` as a float if it is a finite number within the bounds."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _wrong(where, "a finite number", value)
    if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
        raise _wrong(where, _range("a number", minimum, maximum), value)
    return float(value)


def _range(what: str, minimum: float | None, maximum: float | None) -> str:
    low, high = _bound(minimum), _bound(maximum)
    if minimum is not None and maximum is not None:
        return f"{what} from {low} to {high}"
    if minimum is not None:
        return f"{what} from {low} up"
    return f"{what} of at most {high}"


def _bound(value: float | None) -> str:
    if value is None:
        return ""
    return f"{value:,}" if isinstance(value, int) else f"{value:g}"


def as_str(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise _wrong(where, "text", value)
    return value


def as_bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise _wrong(where, "true or false", value)
    return value


def as_list(value: Any, where: str) -> list[Any]:
    if not isinstance(value, list):
        raise _wrong(where, "a list", value)
    return value


def as_object(value: Any, where: str) -> Mapping[str, Any]:
    if not isinstance(value, Mapping):
        raise _wrong(where, "an object", value)
    return value


class Fields:
    """A decoded JSON object read key by key, each value's type checked.

    `where` is the object's path in its document ("" at the top, "runs[3]"
    inside): an error names the key under it. A key that is absent takes
    `default` when one is given, else is an error; null is a value of its
    own, let through only where the caller says (`optional`).
    """

    def __init__(self, doc: Any, where: str = "") -> None:
        self.where = where
        self.doc = as_object(doc, where or "the document")

    def path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def has(self, key: str) -> bool:
        return key in self.doc

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key in self.doc:
            return self.doc[key]
        if default is _MISSING:
            raise JsonError(f"{self.path(key)} is missing")
        return default

    def integer(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: int | None = None,
        maximum: int | None = None,
        optional: bool = False,
    ) -> Any:
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return as_int(value, self.path(key), minimum=minimum, maximum=maximum)

    def number(
        self,
        key: str,
        default: Any = _MISSING,
        *,
        minimum: float | None = None,
        maximum: float | None = None,
        optional: bool = False,
    ) -> Any:
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return as_number(value, self.path(key), minimum=minimum, maximum=maximum)

    def text(self, key: str, default: Any = _MISSING, *, optional: bool = False) -> Any:
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return as_str(value, self.path(key))

    def flag(self, key: str, default: Any = _MISSING, *, optional: bool = False) -> Any:
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return as_bool(value, self.path(key))

    def array(self, key: str, default: Any = _MISSING, *, optional: bool = False) -> Any:
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return as_list(value, self.path(key))

    def object(self, key: str, default: Any = _MISSING, *, optional: bool = False) -> Any:
        """The object under `key` as Fields (or `default`, or None when optional)."""
        value = self.raw(key, default)
        if (value is None and optional) or (value is default and default is not _MISSING):
            return value
        return Fields(value, self.path(key))

    def items(self, key: str, default: Any = _MISSING) -> Iterator[tuple[str, Any]]:
        """(path, item) for each item of the list under `key`: "runs[0]", "runs[1]", ..."""
        values = self.array(key, default)
        for i, v in enumerate(values or ()):
            yield f"{self.path(key)}[{i}]", v

    def texts(self, key: str, default: Any = _MISSING) -> list[str]:
        """The list of text under `key`."""
        return [as_str(v, where) for where, v in self.items(key, default)]
