"""One self-contained HTML page of a run: the report's text with its figures embedded.

`build_html(out_dir)` reads ``report.md`` and the PNG figures of an earlier run in ``out_dir``
(the demo's, or any run that left a ``report.md``) and writes ``report.html``: the Markdown
subset the reports use (headings, paragraphs, lists, tables, inline code, bold), a table of
contents, and each figure embedded as a base64 data URI after the first section that names it
(``name.png`` in the text; figures named nowhere go at the end). Nothing is fetched: the page
opens offline, mails as one file, and prints. A small inline script records each image's
rendered size on load (``data-size``), which the browser test reads.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path

from ..atomic import write_text_atomic
from ..errors import FlexrocketError

_CSS = """
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", sans-serif; color: #1b1f23;
       max-width: 1100px; margin: 2em auto; padding: 0 1.5em; }
h1 { border-bottom: 2px solid #0b5394; padding-bottom: .3em; }
h2 { border-bottom: 1px solid #ccd; margin-top: 2.2em; padding-bottom: .2em; }
table { border-collapse: collapse; margin: 1em 0; font-size: 13px; }
th, td { border: 1px solid #ccd; padding: 3px 8px; }
th { background: #eef2f8; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
code { background: #f3f4f6; padding: 0 .25em; border-radius: 3px; font-size: 90%; }
figure { margin: 1.2em 0; }
figure img { max-width: 100%; height: auto; border: 1px solid #e3e6ea; }
figcaption { color: #555; font-size: 13px; }
nav { background: #f7f9fc; border: 1px solid #e3e6ea; padding: .5em 1.2em; }
nav ol { margin: .3em 0; }
"""

_SCRIPT = """
window.addEventListener("load", function () {
  document.querySelectorAll("img").forEach(function (im) {
    im.setAttribute("data-size", im.naturalWidth + "x" + im.naturalHeight);
  });
  document.body.setAttribute("data-loaded", "1");
});
"""

_NUM = re.compile(r"^[−+\-]?[\d.,]+(e[−+\-]?\d+)?( ?[%a-zA-Z/·²³°]*)?$")
_PNG_REF = re.compile(r"`?([\w.\-]+\.png)`?")


def _inline(text: str) -> str:
    """Escape, then `code` and **bold**."""
    out = []
    for k, part in enumerate(text.split("`")):
        esc = html.escape(part, quote=False)
        if k % 2:
            out.append(f"<code>{esc}</code>")
        else:
            out.append(re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", esc))
    return "".join(out)


def _cells(row: str) -> list[str]:
    return [c.strip() for c in row.strip().strip("|").split("|")]


def _table(rows: list[str]) -> str:
    head = _cells(rows[0])
    body = [_cells(r) for r in rows[2:]] if len(rows) > 1 and set(rows[1]) <= set("|-: ") \
        else [_cells(r) for r in rows[1:]]
    th = "".join(f"<th>{_inline(c)}</th>" for c in head)
    trs = []
    for r in body:
        tds = "".join(f'<td class="num">{_inline(c)}</td>' if _NUM.match(c) else
                      f"<td>{_inline(c)}</td>" for c in r)
        trs.append(f"<tr>{tds}</tr>")
    return f"<table><thead><tr>{th}</tr></thead><tbody>{''.join(trs)}</tbody></table>"


def markdown_to_html(text: str) -> list[tuple[str, str, str]]:
    """The report's Markdown as sections: (level-2 title or '', anchor, HTML body).

    Parameters
    ----------
    text : str
        The Markdown (the subset of the module docstring).

    Returns
    -------
    list of tuple of (str, str, str)
        Per section: its ``##`` title (``''`` for the text before the first, anchor ``top``),
        its anchor (the title's lower-case words joined by ``-``) and its body as HTML.
    """
    sections: list[tuple[str, str, list[str]]] = [("", "top", [])]
    para: list[str] = []
    items: list[str] = []
    table: list[str] = []

    def flush():
        body = sections[-1][2]
        if para:
            body.append(f"<p>{_inline(' '.join(para))}</p>")
            para.clear()
        if items:
            body.append("<ul>" + "".join(f"<li>{_inline(i)}</li>" for i in items) + "</ul>")
            items.clear()
        if table:
            body.append(_table(table))
            table.clear()

    for line in text.splitlines():
        s = line.rstrip()
        if s.startswith("|"):
            if para or items:
                flush()
            table.append(s)
            continue
        if table:
            flush()
        if not s.strip():
            flush()
        elif s.startswith("## "):
            flush()
            title = s[3:].strip()
            anchor = re.sub(r"[^a-z0-9]+", "-", title.lower()).strip("-") or f"s{len(sections)}"
            sections.append((title, anchor, []))
        elif s.startswith("# "):
            flush()
            sections[-1][2].append(f"<h1>{_inline(s[2:].strip())}</h1>")
        elif s.startswith("### "):
            flush()
            sections[-1][2].append(f"<h3>{_inline(s[4:].strip())}</h3>")
        elif s.lstrip().startswith("- "):
            if para:
                flush()
            items.append(s.lstrip()[2:])
        elif items and s.startswith("  "):
            items[-1] += " " + s.strip()
        else:
            para.append(s.strip())
    flush()
    return [(t, a, "\n".join(b)) for t, a, b in sections]


def _figure(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    name = html.escape(path.name)
    return (f'<figure><img alt="{name}" src="data:image/png;base64,{data}">'
            f"<figcaption>{name}</figcaption></figure>")


def build_html(out_dir: str | Path, *, title: str | None = None) -> Path:
    """Write ``out_dir/report.html`` from ``report.md`` and the PNGs beside it (module
    docstring); returns its path.

    Parameters
    ----------
    out_dir : str or path
        The run's folder, holding ``report.md`` and its PNG figures.
    title : str, optional
        The page's title (default the report's first ``#`` heading, else ``flexrocket
        report``).

    Returns
    -------
    pathlib.Path
        ``out_dir/report.html``, written atomically.

    Raises
    ------
    FlexrocketError
        When ``out_dir`` has no ``report.md``.
    """
    out = Path(out_dir)
    md = out / "report.md"
    if not md.is_file():
        raise FlexrocketError(f"{out}: no report.md here (is this the folder of a flexrocket "
                              "demo run? `flexrocket demo --out DIR` writes one)")
    text = md.read_text(encoding="utf-8-sig")
    pngs = {p.name: p for p in sorted(out.glob("*.png"))}
    sections = markdown_to_html(text)
    placed: set[str] = set()
    parts, toc = [], []
    for sec_title, anchor, body in sections:
        figs = []
        for name in _PNG_REF.findall(body):
            if name in pngs and name not in placed:
                placed.add(name)
                figs.append(_figure(pngs[name]))
        if sec_title:
            toc.append(f'<li><a href="#{anchor}">{_inline(sec_title)}</a></li>')
            parts.append(f'<section id="{anchor}"><h2>{_inline(sec_title)}</h2>\n{body}\n'
                         + "\n".join(figs) + "</section>")
        else:
            parts.append(body + "\n".join(figs))
    rest = [_figure(p) for n, p in pngs.items() if n not in placed]
    if rest:
        toc.append('<li><a href="#more-figures">More figures</a></li>')
        parts.append('<section id="more-figures"><h2>More figures</h2>' + "\n".join(rest)
                     + "</section>")
    head_title = title or (re.search(r"^# (.+)$", text, re.M) or [None, "flexrocket report"])[1]
    page = ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>{html.escape(head_title)}</title>"
            '<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<style>{_CSS}</style><script>{_SCRIPT}</script></head><body>\n"
            + parts[0]
            + (f"<nav><strong>Contents</strong><ol>{''.join(toc)}</ol></nav>\n" if toc else "")
            + "\n".join(parts[1:]) + "\n</body></html>\n")
    target = out / "report.html"
    write_text_atomic(target, page)
    return target


__all__ = ["build_html", "markdown_to_html"]
