"""A report as a list of blocks, rendered to Markdown and to self-contained HTML.

Example
-------
>>> r = Report("Study")
>>> r.heading("Stiffness")
>>> r.table(["quantity", "ours", "paper"], [["K_ave [N/um]", "451.47", "451.47"]])
>>> "| K_ave [N/um] | 451.47 | 451.47 |" in r.markdown()
True
"""

from __future__ import annotations

import base64
import html
from pathlib import Path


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
        self.blocks.append(("table", [str(h) for h in header], [[str(v) for v in row] for row in rows]))

    def figure(self, path, caption: str):
        """A figure file; the Markdown links it relative to the report, the HTML embeds it."""
        self.blocks.append(("figure", Path(path), caption))

    def figures(self) -> list[Path]:
        """Every figure file the report links to."""
        return [b[1] for b in self.blocks if b[0] == "figure"]

    def markdown(self, base: Path | None = None) -> str:
        out = [f"# {self.title}", ""]
        for kind, *data in self.blocks:
            if kind == "heading":
                out += [f"## {data[0]}", ""]
            elif kind == "paragraph":
                out += [data[0], ""]
            elif kind == "table":
                header, rows = data
                out.append("| " + " | ".join(header) + " |")
                out.append("|" + "|".join("---" for _ in header) + "|")
                out += ["| " + " | ".join(row) + " |" for row in rows]
                out.append("")
            else:
                path, caption = data
                link = path.relative_to(base) if base and path.is_relative_to(base) else path
                out += [f"![{caption}]({link.as_posix()})", "", f"*{caption}*", ""]
        return "\n".join(out)

    def html(self) -> str:
        e = html.escape
        body = [f"<h1>{e(self.title)}</h1>"]
        for kind, *data in self.blocks:
            if kind == "heading":
                body.append(f"<h2>{e(data[0])}</h2>")
            elif kind == "paragraph":
                body.append(f"<p>{e(data[0])}</p>")
            elif kind == "table":
                header, rows = data
                head = "".join(f"<th>{e(h)}</th>" for h in header)
                cells = "".join("<tr>" + "".join(f"<td>{e(v)}</td>" for v in row) + "</tr>" for row in rows)
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{cells}</tbody></table>")
            else:
                path, caption = data
                mime = "image/svg+xml" if path.suffix == ".svg" else "image/png"
                encoded = base64.b64encode(path.read_bytes()).decode("ascii")
                body.append(f'<figure><img alt="{e(caption)}" src="data:{mime};base64,{encoded}">'
                            f"<figcaption>{e(caption)}</figcaption></figure>")
        style = ("body{font-family:sans-serif;max-width:1000px;margin:2em auto;line-height:1.4}"
                 "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:.3em .6em;"
                 "text-align:right}th{background:#eee}img{max-width:100%}figcaption{font-style:italic}")
        return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{e(self.title)}</title>"
                f"<style>{style}</style></head><body>{''.join(body)}</body></html>\n")
