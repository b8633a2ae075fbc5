"""Text from files made safe for where it is shown: the terminal, HTML, LaTeX.

A vehicle's ``name`` comes from a file anyone may write.  On a terminal its
escape sequences would move the cursor or recolour the screen, and a newline
would split a table's header; in the report's HTML ``<script>`` would run, and
in its LaTeX ``\\input`` or ``#`` would be read as commands.
"""

from __future__ import annotations

import html
import re
import unicodedata

__all__ = ["terminal_text", "html_text", "markdown_text", "latex_text"]

#: C0 and C1 control characters (ESC, CR, LF, TAB, BEL, ..., DEL, CSI) and the
#: Unicode line and bidi-override controls, which reorder what is shown.
_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")

_LATEX = {"\\": r"\textbackslash{}", "{": r"\{", "}": r"\}", "#": r"\#", "$": r"\$",
          "%": r"\%", "&": r"\&", "_": r"\_", "^": r"\textasciicircum{}",
          "~": r"\textasciitilde{}"}


#: Terminal escape sequences: CSI (``ESC [ ... m``), OSC (``ESC ] ... BEL``), two-byte ESC x.
_ESCAPE = re.compile(r"\x1b\[[0-?]*[ -/]*[@-~]|\x1b\][^\x07\x1b]*(?:\x07|\x1b\\)?|\x1b[@-_]?"
                     "|\x9b[0-?]*[ -/]*[@-~]")


def terminal_text(text) -> str:
    """``text`` as one line of printable characters: escape sequences are removed,
    each run of other control characters (newlines, tabs) becomes one space, the
    ends are stripped."""
    text = _ESCAPE.sub("", unicodedata.normalize("NFC", str(text)))
    return re.sub(" {2,}", " ", _CONTROL.sub(" ", text)).strip()


def html_text(text) -> str:
    """``text`` escaped for HTML element content and attribute values (one line)."""
    return html.escape(terminal_text(text), quote=True)


#: Characters Markdown (with TeX math) reads as markup.
_MARKDOWN = re.compile(r"([\\`*_{}\[\]#|$~^<>&])")


def markdown_text(text) -> str:
    """``text`` for Markdown that becomes HTML and LaTeX (via pandoc): its markup
    characters backslash-escaped, ``<``, ``>`` and ``&`` as HTML entities."""
    out = _MARKDOWN.sub(lambda m: {"<": "&lt;", ">": "&gt;", "&": "&amp;"}.get(
        m.group(1), "\\" + m.group(1)), terminal_text(text))
    return out


def latex_text(text) -> str:
    """``text`` with LaTeX's special characters written as literals (one line)."""
    return "".join(_LATEX.get(ch, ch) for ch in terminal_text(text))
