"""A report as a list of blocks, rendered to Markdown and to self-contained HTML.

Both renderings open with a table of contents that links every heading. A table column
whose every cell is zero is left out, with a note under the table that says so.

Example
-------
>>> r = Report("Study")
>>> r.heading("Stiffness")
>>> r.table(["quantity", "ours", "paper", "failed"], [["K_ave [N/um]", "451.47", "451.47", "0"]])
>>> md = r.markdown()
>>> "| K_ave [N/um] | 451.47 | 451.47 |" in md, "- [Stiffness][stiffness]" in md, "[stiffness]: #stiffness" in md
(True, True, True)
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path


def anchor(text: str, taken: set) -> str:
    """The anchor GitHub gives a heading: lower case, punctuation dropped, spaces as hyphens,
    ``-1``, ``-2``... after a repeat; the anchor is added to ``taken``.

    Example
    -------
    >>> taken = set()
    >>> anchor("Gear mesh stiffness (paper eq. 4, Fig. 3)", taken), anchor("Run", taken), anchor("Run", taken)
    ('gear-mesh-stiffness-paper-eq-4-fig-3', 'run', 'run-1')
    """
    base = re.sub(r"[^\w\- ]", "", text.lower()).replace(" ", "-")
    slug, n = base, 0
    while slug in taken:
        n += 1
        slug = f"{base}-{n}"
    taken.add(slug)
    return slug


def _escaped(text: str) -> str:
    """Markdown link text: brackets escaped (units such as "[rpm]" would end the link)."""
    return re.sub(r"([\[\]])", r"\\\1", text)


def _table_row(cells) -> str:
    """A Markdown table row; a "|" inside a cell (as in "max|X1|") is escaped, else it would split the cell."""
    return "| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |"


def _dropped_note(dropped) -> str:
    return f"Left out, 0 in every row: {', '.join(dropped)}."


def _is_zero(cell: str) -> bool:
    try:
        return float(cell) == 0.0
    except ValueError:
        return False


class Report:
    """Headings, paragraphs, tables and figures, in order."""

    def __init__(self, title: str):
        self.title = title
        self.blocks = []

    def heading(self, text: str):
        self.blocks.append(("heading", text))

    def paragraph(self, text: str):
        self.blocks.append(("paragraph", text))

    def table(self, header, rows):
        """A table of strings; a column whose every cell reads as zero ("0", "0.0", "-0") is left out.

        Parameters
        ----------
        header : sequence
            Column names.
        rows : sequence of sequence
            Cells, one row per entry; any value, written with ``str``.
        """
        header = [str(h) for h in header]
        rows = [[str(v) for v in row] for row in rows]
        zero = {j for j in range(len(header)) if rows and all(_is_zero(row[j]) for row in rows)}
        self.blocks.append(("table", [h for j, h in enumerate(header) if j not in zero],
                            [[v for j, v in enumerate(row) if j not in zero] for row in rows],
                            [header[j] for j in sorted(zero)]))

    def figure(self, path, caption: str):
        """A figure file; the Markdown links it relative to the report, the HTML embeds it."""
        self.blocks.append(("figure", Path(path), caption))

    def figures(self) -> list[Path]:
        """Every figure file the report links to."""
        return [b[1] for b in self.blocks if b[0] == "figure"]

    def anchors(self) -> list[tuple[str, str]]:
        """``(heading, anchor)`` of every heading, in order (:func:`anchor`)."""
        taken = set()
        return [(b[1], anchor(b[1], taken)) for b in self.blocks if b[0] == "heading"]

    def markdown(self, base: Path | None = None) -> str:
        anchors = self.anchors()
        out = [f"# {self.title}", ""]
        if anchors:
            # reference links: the inline ones, ](...), are the report's files
            out += ["**Contents**", "", *(f"- [{_escaped(text)}][{slug}]" for text, slug in anchors), "",
                    *(f"[{slug}]: #{slug}" for _, slug in anchors), ""]
        for kind, *data in self.blocks:
            if kind == "heading":
                out += [f"## {data[0]}", ""]
            elif kind == "paragraph":
                out += [data[0], ""]
            elif kind == "table":
                header, rows, dropped = data
                out.append(_table_row(header))
                out.append("|" + "|".join("---" for _ in header) + "|")
                out += [_table_row(row) for row in rows]
                out += ["", f"*{_dropped_note(dropped)}*"] if dropped else []
                out.append("")
            else:
                path, caption = data
                link = path.relative_to(base) if base and path.is_relative_to(base) else path
                out += [f"![{caption}]({link.as_posix()})", "", f"*{caption}*", ""]
        return "\n".join(out)

    def html(self) -> str:
        e = html.escape
        anchors = iter(self.anchors())
        contents = "".join(f'<li><a href="#{slug}">{e(text)}</a></li>' for text, slug in self.anchors())
        body = [f"<h1>{e(self.title)}</h1>"]
        if contents:
            body.append(f"<nav><p><b>Contents</b></p><ul>{contents}</ul></nav>")
        for kind, *data in self.blocks:
            if kind == "heading":
                text, slug = next(anchors)
                body.append(f'<h2 id="{slug}">{e(text)}</h2>')
            elif kind == "paragraph":
                body.append(f"<p>{e(data[0])}</p>")
            elif kind == "table":
                header, rows, dropped = data
                head = "".join(f"<th>{e(h)}</th>" for h in header)
                cells = "".join("<tr>" + "".join(f"<td>{e(v)}</td>" for v in row) + "</tr>" for row in rows)
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{cells}</tbody></table>")
                if dropped:
                    body.append(f'<p class="note">{e(_dropped_note(dropped))}</p>')
            else:
                path, caption = data
                mime = "image/svg+xml" if path.suffix == ".svg" else "image/png"
                encoded = base64.b64encode(path.read_bytes()).decode("ascii")
                body.append(f'<figure><img alt="{e(caption)}" src="data:{mime};base64,{encoded}">'
                            f"<figcaption>{e(caption)}</figcaption></figure>")
        style = ("body{font-family:sans-serif;max-width:1000px;margin:2em auto;line-height:1.4}"
                 "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.3em .6em;"
                 "text-align:right}th{background:#eee}img{max-width:100%}figcaption{font-style:italic}"
                 "nav ul{columns:2}.note{font-style:italic;font-size:90%}")
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(self.title)}</title>"
                f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")
