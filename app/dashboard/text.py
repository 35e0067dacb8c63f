"""Untrusted text (design names, file names, CSV cells, error messages that echo a value)
made safe for viser markdown, which renders raw HTML and GitHub-flavoured markdown.

Every string that did not come from this package's own source goes through `safe` (or
`error_text` for an exception, `quoted` for a short value) before it is put into markdown;
nothing else here builds markdown. A short echoed value inside a message is
`notchtube.solvers.design.excerpt` (the one helper for it); this module only adds the
one-line clean-up and the escaping markdown needs.
"""

from __future__ import annotations

import re

EXCERPT_CHARS = 60
"""Longest run of echoed characters without a space (a value, a name), and longest
`quoted` value, characters."""
MESSAGE_CHARS = 300
"""Longest escaped message before its middle is cut out, characters (before escaping)."""
ELLIPSIS = "…"

_UNSAFE = re.compile(r"[\ud800-\udfff\x00-\x1f\x7f-\x9f\u2028\u2029]")
"""Lone surrogates (cannot be sent as UTF-8) and control/line-separator characters."""
_LONG_WORD = re.compile(rf"\S{{{EXCERPT_CHARS + 1},}}")
_ALWAYS = frozenset("\\`*_{}[]()<>&#|~!\"'")
"""HTML- and markdown-significant characters, escaped wherever they are."""
_AT_START = frozenset("-+=.:")
"""Escaped only at the start, where they could open a list or a rule; ':' also before
'//' (no bare URL becomes a link). They are in every number, key and sentence."""
_SYNTAX = re.compile("[" + re.escape("".join(_ALWAYS | _AT_START)) + "]")


def one_line(text: str, limit: int = MESSAGE_CHARS) -> str:
    """`text` (a message) as one line of sendable characters: lone surrogates and control characters
    replaced, each run of more than EXCERPT_CHARS non-space characters cut to that many
    plus an ellipsis, and at most `limit` characters (the middle cut out, so a message
    keeps its key at the start and its limit at the end). Not escaped."""
    line = _UNSAFE.sub(lambda m: " " if m.group() in "\n\r\t" else "\ufffd", text)
    line = _LONG_WORD.sub(lambda m: m.group()[:EXCERPT_CHARS] + ELLIPSIS, line)
    if len(line) > limit:
        head = (2 * limit) // 3
        line = line[:head] + f" {ELLIPSIS} " + line[len(line) - (limit - head) :]
    return line


def escape(text: str) -> str:
    """`text` shown literally in markdown: HTML and markdown syntax characters as numeric
    entities (which CommonMark and HTML show as the character, never as markup)."""

    def entity(match: re.Match[str]) -> str:
        char, start = match.group(), match.start()
        if char in _ALWAYS or start == 0 or text.startswith("//", start + 1):
            return f"&#{ord(char)};"
        return char

    return _SYNTAX.sub(entity, text)


def safe(value: object, limit: int = MESSAGE_CHARS) -> str:
    """Untrusted `value` (str() of it) ready to put into markdown: `one_line`, then
    `escape`."""
    return escape(one_line(str(value), limit))


def quoted(value: object) -> str:
    """A short untrusted value (a name, a file name, a cell) in quotes, ready for
    markdown: at most EXCERPT_CHARS characters, escaped (the markdown form of
    `excerpt`, in typographic quotes)."""
    line = one_line(str(value))
    if len(line) > EXCERPT_CHARS:
        line = line[:EXCERPT_CHARS] + ELLIPSIS
    return "“" + escape(line) + "”"


def error_text(exc: BaseException) -> str:
    """One escaped line for the user from an exception: its message (which names the
    key, the value and the limit for a DesignError), never the Python class name."""
    message = str(exc).strip()
    if isinstance(exc, KeyError) and len(exc.args) == 1:
        message = f"missing {exc.args[0]}"
    return safe(message or "internal error (see the server log)")
