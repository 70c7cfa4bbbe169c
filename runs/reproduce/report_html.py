"""report.html: the report's blocks (runs.reproduce.document) as one self-contained
HTML page: every figure embedded as a base64 PNG data URI, the style inline,
nothing fetched from anywhere (it opens from the file system, with no server)."""

from __future__ import annotations

import html
import re

from runs.reproduce.report_md import WALL_END, WALL_START

__all__ = ["render"]

_STYLE = """
body { font-family: sans-serif; max-width: 72em; margin: 2em auto; padding: 0 1em;
       line-height: 1.4; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
caption { caption-side: top; text-align: left; font-style: italic; padding: 0.3em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; vertical-align: top; }
th { background: #eee; }
figure { margin: 1em 0 2em; }
figure img { max-width: 100%; border: 1px solid #ddd; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; font-size: 0.85em; }
code { background: #f1f1f1; padding: 0 0.2em; }
#wall-times { border-left: 4px solid #999; padding-left: 1em; }
"""


def _inline(text: str) -> str:
    """Escaped text with the Markdown the blocks use: **bold** and `code`."""
    out = html.escape(str(text), quote=False)
    out = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", out)
    return re.sub(r"`(.+?)`", r"<code>\1</code>", out)


def _table(header, rows, caption=None) -> list[str]:
    lines = ["<table>"]
    if caption:
        lines.append(f"<caption>{_inline(caption)}</caption>")
    lines.append("<thead><tr>" + "".join(f"<th>{_inline(h)}</th>" for h in header)
                 + "</tr></thead>")
    lines.append("<tbody>")
    lines += ["<tr>" + "".join(f"<td>{_inline(c)}</td>" for c in row) + "</tr>" for row in rows]
    return lines + ["</tbody>", "</table>"]


def _block(block: dict) -> list[str]:
    kind = block["kind"]
    if kind == "h1":
        return [f"<h1>{_inline(block['text'])}</h1>"]
    if kind == "h2":
        return [f"<h2 id=\"{html.escape(block['id'])}\">{_inline(block['text'])}</h2>"]
    if kind == "p":
        return [f"<p>{_inline(block['text'])}</p>"]
    if kind == "list":
        return ["<ul>", *(f"<li>{_inline(item)}</li>" for item in block["items"]), "</ul>"]
    if kind == "table":
        return _table(block["header"], block["rows"], block["caption"])
    if kind == "figure":
        title = html.escape(block["title"])
        return [f"<figure id=\"figure-{html.escape(block['name'])}\">",
                f"<img alt=\"{title}\" src=\"data:image/png;base64,{block['png']}\">",
                f"<figcaption>{title}</figcaption>", "</figure>"]
    if kind == "pre":
        return [f"<pre>{html.escape(block['text'], quote=False)}</pre>"]
    if kind == "wall":
        return [WALL_START, "<section id=\"wall-times\">", "<h3>Wall time per part</h3>",
                *_table(block["header"], block["rows"]), "</section>", WALL_END]
    raise ValueError(f"unknown block kind {kind!r}")


def render(blocks) -> str:
    title = next((b["text"] for b in blocks if b["kind"] == "h1"), "synvis reproduce")
    lines = ["<!DOCTYPE html>", "<html lang=\"en\">", "<head>", "<meta charset=\"utf-8\">",
             f"<title>{html.escape(title)}</title>", f"<style>{_STYLE}</style>", "</head>",
             "<body>"]
    for block in blocks:
        lines += _block(block)
    return "\n".join(lines + ["</body>", "</html>"]) + "\n"
