"""Reading OpenFOAM dictionaries as text (constant/polyMesh/boundary, constant/thermophysicalProperties): comments
removed, a named sub-dictionary's body, a keyword's value. Enough for the few entries the readers take; not a
parser of the whole format (no #include, no $macros)."""

from __future__ import annotations

import re


def read_without_comments(path) -> str:
    """The file's text without its /* ... */ and // comments."""
    with open(path) as fh:
        text = fh.read()
    return re.sub(r"//.*", "", re.sub(r"/\*.*?\*/", "", text, flags=re.S))


def block(text: str, name: str) -> str | None:
    """The body of the first dictionary ``name { ... }`` (nested braces allowed), or None."""
    m = re.search(r"\b" + re.escape(name) + r"\s*\{", text)
    if m is None:
        return None
    depth, i = 1, m.end()
    while depth and i < len(text):
        depth += {"{": 1, "}": -1}.get(text[i], 0)
        i += 1
    return text[m.end(): i - 1]


def entry(body: str, key: str) -> str | None:
    """The value of ``key value;`` in a dictionary body, or None."""
    m = re.search(r"(?:^|[\s;{}])" + re.escape(key) + r"\s+([^;{}]+);", body)
    return m.group(1).strip() if m else None
