"""The report's Markdown tables as LaTeX table floats for the PDF (physics-free).

A generated table ("**Table n.** caption", blank line, pipe table) becomes a ``table``
float with its caption above: never split from its table, never run off a page
(``longtable`` does, beside floats).  Pandoc gives a wide table paragraph columns whose
shares of the line follow the Markdown's dashes; a column whose longest word is wider
than its share runs into the next column or the margin (issue 17: Table 7's
"corrected"), so each column gets at least the width of its longest word, taken from
the columns that can wrap.
"""

from __future__ import annotations

import re

TABLE_MD = re.compile(r"(\*\*Table \d+\.\*\*[^\n]*\n\n(?:\|[^\n]*\|\n?)+)")

#: The text block's width (A4, 2.3 cm side margins: reports/templates/stagesep_latex) and
#: LaTeX's default \tabcolsep, in pt.
LINE_WIDTH_PT, TABCOLSEP_PT = 595.28 - 2 * 2.3 / 2.54 * 72, 6.0
#: Width of one character of a table's \small text, generous (Latin Modern 10 pt: 4.4-5 pt
#: for lower case and digits), and the slack kept per column.
CHAR_PT, SLACK_PT = 5.3, 2.0
#: A column's share of the line width in pandoc's LaTeX table (\real{0.2500}).
COLUMN_SHARE = re.compile(r"\\real\{([0-9.]+)\}")


def _cells(table: str) -> list[list[str]]:
    """The cell texts of a pipe table, the rule row left out."""
    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in table.strip().splitlines()]
    return [r for r in rows if not all(re.fullmatch(r":?-+:?", c) for c in r if c)]


def visible_text(word: str) -> str:
    """A word as printed, roughly: math and Markdown marks dropped."""
    word = re.sub(r"\$([^$]*)\$", lambda m: re.sub(r"\\[A-Za-z]+|[{}^_\\]", "", m.group(1)), word)
    return word.replace("`", "").replace("*", "")


def least_shares(table: str) -> list[float]:
    """Per column, the share of the line its longest word needs (pandoc's paragraph
    columns: line width less 2 (n - 1) \\tabcolsep, shared)."""
    rows = _cells(table)
    n = max(len(r) for r in rows)
    free = LINE_WIDTH_PT - 2 * (n - 1) * TABCOLSEP_PT
    longest = [max((len(visible_text(w)) for r in rows if j < len(r) for w in r[j].split()), default=0)
               for j in range(n)]
    return [(k * CHAR_PT + SLACK_PT) / free for k in longest]


def widened(shares: list[float], least: list[float]) -> list[float]:
    """Shares at least ``least``, summing as before: what a column gains is taken from
    the columns with room above their least, in proportion to that room."""
    new = [max(s, m) for s, m in zip(shares, least)]
    excess = sum(new) - sum(shares)
    room = [max(s - m, 0.0) for s, m in zip(new, least)]
    if excess <= 0 or sum(room) <= excess:      # nothing to move, or no way to fit: as given
        return list(shares)
    return [s - excess * r / sum(room) for s, r in zip(new, room)]


def latex_table(md: str) -> str:
    """A generated Markdown table as a LaTeX ``table`` float (caption above)."""
    from nbconvert.filters.pandoc import convert_pandoc

    cap, _, table = md.strip().partition("\n\n")
    fmt = "markdown+tex_math_double_backslash"
    tex = convert_pandoc(table, fmt, "latex")
    tex = tex.replace("\\begin{longtable}[]{", "\\begin{tabular}{")
    if "\\endlastfoot" in tex:
        tex = re.sub(r"\\bottomrule(\\noalign\{\})?\s*\\endlastfoot", "", tex)
        tex = tex.replace("\\end{longtable}", "\\bottomrule\n\\end{tabular}")
    tex = tex.replace("\\end{longtable}", "\\end{tabular}")
    tex = re.sub(r"\\end(first)?head|\\end(last)?foot", "", tex)
    tex = tex.replace("\\columnwidth", "\\linewidth")
    shares = [float(s) for s in COLUMN_SHARE.findall(tex)]
    if shares:                           # paragraph columns: none narrower than its words
        new = iter(widened(shares, least_shares(table)))
        tex = COLUMN_SHARE.sub(lambda m: f"\\real{{{next(new):.4f}}}", tex)
    return ("\\begin{table}[htbp]\n\\small\n" + convert_pandoc(cap, fmt, "latex")
            + "\n\\vspace{0.2em}\n\n" + tex + "\n\\end{table}\n")
