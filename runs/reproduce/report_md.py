"""report.md: the report's blocks (runs.reproduce.document) as Markdown, the figures
as files beside it (figures/<name>.png)."""

from __future__ import annotations

__all__ = ["WALL_END", "WALL_START", "render"]

#: The wall times sit between these two lines (the only lines two identical runs
#: differ in).
WALL_START = "<!-- wall times: the only part of this report that differs between runs -->"
WALL_END = "<!-- end of wall times -->"


def _cell(text: str) -> str:
    return str(text).replace("|", "\\|").replace("\n", " ")


def _table(header, rows) -> list[str]:
    lines = ["| " + " | ".join(_cell(h) for h in header) + " |",
             "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(_cell(c) for c in row) + " |" for row in rows]
    return lines + [""]


def _block(block: dict) -> list[str]:
    kind = block["kind"]
    if kind == "h1":
        return [f"# {block['text']}", ""]
    if kind == "h2":
        return [f"## {block['text']}", ""]
    if kind == "p":
        return [block["text"], ""]
    if kind == "list":
        return [f"- {item}" for item in block["items"]] + [""]
    if kind == "table":
        return [block["caption"], ""] + _table(block["header"], block["rows"])
    if kind == "figure":
        return [f"![{block['title']}](figures/{block['name']}.png)", "",
                f"*{block['title']}*", ""]
    if kind == "pre":
        return ["```", block["text"], "```", ""]
    if kind == "wall":
        return [WALL_START, "", "### Wall time per part", ""] + \
            _table(block["header"], block["rows"]) + [WALL_END, ""]
    raise ValueError(f"unknown block kind {kind!r}")


def render(blocks) -> str:
    lines = []
    for block in blocks:
        lines += _block(block)
    return "\n".join(lines).rstrip("\n") + "\n"
