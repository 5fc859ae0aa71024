"""Names as a colour-science user spells them, and messages in Python's words.

Metamer's built-in names are lower case (``d65``, ``newton``, ``jakob2019``); colour-science
spells the same things ``"D65"``, ``"FL11"``, ``"Newton"``, ``"Jakob 2019"`` or
``"CIE 1931 2 Degree Standard Observer"``. :func:`spelled` turns those spellings into Metamer's,
so either works; a name that is a file is left exactly as given. :func:`python_words` rewrites
the core's messages, which name the command line's flags (``--rgb-space``), with the keywords
of this package (``rgb_space=``).
"""

from __future__ import annotations

import os
import re
from typing import Any, Callable, Dict

# colour-science's names of the curves Metamer ships, lower-cased (colour.MSDS_CMFS,
# colour.SDS_ILLUMINANTS, colour.RGB_COLOURSPACES), and what Metamer calls them.
_ALIASES: Dict[str, Dict[str, str]] = {
    "response": {
        "cie 1931 2 degree standard observer": "cie1931-xyz",
        "cie 1964 10 degree standard observer": "cie1964-xyz",
        "cie 2015 2 degree standard observer": "cie2015-2-xyz",
        "cie 2015 10 degree standard observer": "cie2015-10-xyz",
        "wright & guild 1931 2 degree rgb cmfs": "cie1931-rgb",
        "stockman & sharpe 2 degree cone fundamentals": "lms",
        "srgb": "srgb",
    },
    "illuminant": {"fl2": "f2", "fl7": "f7", "fl11": "f11"},
}


def _is_file(name: str) -> bool:
    """Whether ``name`` names a file rather than a built-in: the core reads a name ending in
    ``.csv`` as a file (after the colon of a mode), and any path is left as given."""
    return (
        os.sep in name
        or (os.altsep is not None and os.altsep in name)
        or name.lower().endswith(".csv")
    )


def spelled(name: object, kind: str) -> object:
    """``name`` as Metamer spells it: case-insensitive, colour-science's names of the same
    curves accepted; anything not a string (curves given as data) and any file name unchanged.

    ``kind`` is ``response``, ``basis``, ``illuminant``, ``solver``, ``order``, ``method``,
    ``mode``, ``constraint`` or ``luminance``.

    >>> spelled("D65", "illuminant"), spelled("Jakob 2019", "method"), spelled("Newton", "solver")
    ('d65', 'jakob2019', 'newton')
    >>> spelled("Reflectance:FL11", "mode"), spelled("CIE 1964 10 Degree Standard Observer", "response")
    ('reflectance:f11', 'cie1964-xyz')
    """
    if not isinstance(name, str):
        return name
    if kind == "mode":
        head, sep, tail = name.strip().partition(":")
        return head.lower() + sep + (spelled(tail, "illuminant") if sep else "")
    if _is_file(name):
        return name
    text = name.strip()
    if kind == "luminance":
        # `channel:NAME` names a channel by its label, which keeps its case.
        head, sep, tail = text.partition(":")
        return head.lower() + sep + tail
    key = text.lower()
    aliases = _ALIASES.get(kind, {})
    if key in aliases:
        return aliases[key]
    if kind == "method":
        # colour.RGB_to_sd / XYZ_to_sd method names ("Jakob 2019", "Mallett 2019", "Smits 1999",
        # "Otsu 2018"): lower case without the space.
        return key.replace(" ", "")
    return key


# The command line's flags in the core's messages, and the keyword each is in Python.
_FLAGS = {
    "--rgb-space linear-srgb": "rgb_space='linear-srgb'",
    "--rgb-space": "rgb_space=",
    "--no-fallback": "fallback=False",
    "--dual-basis": "dual_basis=True",
    "--tolerance": "tolerance",
    "--mode reflectance:ILLUMINANT": "mode='reflectance:ILLUMINANT'",
    "--mode": "mode=",
    "--basis": "basis=",
    "--constraint": "constraints=",
    "--response": "response=",
    "--wavelengths": "wavelengths=",
    "--max-steps": "max_steps=",
}
_FLAG = re.compile("|".join(re.escape(f) for f in sorted(_FLAGS, key=len, reverse=True)))


def python_words(message: str) -> str:
    """The core's ``message`` with each command-line flag it names replaced by this package's
    keyword.

    >>> python_words("the cycle diverged; --dual-basis cures it")
    'the cycle diverged; dual_basis=True cures it'
    """
    return _FLAG.sub(lambda m: _FLAGS[m.group(0)], message)


def call(function: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """An extension call whose ValueError speaks in this package's keywords."""
    try:
        return function(*args, **kwargs)
    except ValueError as e:
        raise ValueError(python_words(str(e))) from None
