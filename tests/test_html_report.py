"""The self-contained HTML report (`results.html`, `flexrocket report`): structure always; in a
headless Chromium where one is installed (Debian's ``chromium``): the page loads, every figure
has a rendered size, no console errors, and a screenshot is written."""

from __future__ import annotations

import base64
import os
import re
import shutil
import struct
import subprocess
from html.parser import HTMLParser

import numpy as np
import pytest

from flexrocket.cli import main
from flexrocket.errors import FlexrocketError
from flexrocket.results.html import build_html, markdown_to_html


def _png(path, w=64, h=32):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(w / 32, h / 32), dpi=32)
    plt.plot(np.arange(3))
    fig.savefig(path, format="png")
    plt.close(fig)


@pytest.fixture()
def run_dir(tmp_path):
    (tmp_path / "report.md").write_text(
        "# flexrocket demo: test <rocket>\n\nCase file: `x.toml`\n\n"
        "## Free-free modes\n\nShapes: `modes_free_free.png`.\n\n"
        "| mode | f [Hz] | kind |\n|---:|---:|---|\n| 1 | 56.6 | bending-y |\n\n"
        "## Ascent\n\n- apogee **10.5 km**\n- wall time 0.4 s\n  continued\n\n"
        "Plots: `modes_free_free.png`, `flight.png`.\n", encoding="utf-8")
    _png(tmp_path / "modes_free_free.png")
    _png(tmp_path / "flight.png")
    _png(tmp_path / "unreferenced.png")
    return tmp_path


class _Collect(HTMLParser):
    def __init__(self):
        super().__init__()
        self.imgs, self.links, self.tags = [], [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if tag == "img":
            self.imgs.append(a)
        if "href" in a or ("src" in a and tag != "img"):
            self.links.append(a.get("href") or a.get("src"))


def test_report_is_self_contained_with_every_figure(run_dir):
    page = build_html(run_dir).read_text(encoding="utf-8")
    p = _Collect()
    p.feed(page)
    assert len(p.imgs) == 3  # two referenced, one under "More figures"
    for img in p.imgs:
        src = img["src"]
        assert src.startswith("data:image/png;base64,")
        raw = base64.b64decode(src.split(",", 1)[1])
        assert raw[:8] == b"\x89PNG\r\n\x1a\n"
        w, h = struct.unpack(">II", raw[16:24])  # IHDR width, height
        assert w > 0 and h > 0
    assert all(link.startswith("#") for link in p.links)  # nothing fetched from outside
    assert "&lt;rocket&gt;" in page  # text is escaped
    assert page.index("modes_free_free.png</figcaption>") < page.index('id="ascent"')
    assert "<strong>10.5 km</strong>" in page and "wall time 0.4 s continued" in page
    assert '<td class="num">56.6</td>' in page and "<td>bending-y</td>" in page


def test_markdown_sections():
    secs = markdown_to_html("# T\n\ntext\n\n## A b\n\n|x|y|\n|-|-|\n|1|2|\n")
    assert [s[0] for s in secs] == ["", "A b"]
    assert secs[1][1] == "a-b" and "<table>" in secs[1][2]


def test_report_command_and_errors(run_dir, tmp_path_factory, capsys):
    assert main(["report", str(run_dir), "--json"]) == 0
    assert (run_dir / "report.html").stat().st_size > 0
    empty = tmp_path_factory.mktemp("empty")
    with pytest.raises(FlexrocketError, match="no report.md"):
        build_html(empty)
    assert main(["report", str(empty)]) == 2


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "headless_shell"):
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.skipif(_chromium() is None, reason="no Chromium on this machine: " + os.environ.get(
    "FLEXROCKET_NO_BROWSER", "Debian's `chromium` package is not installed (`.ci/run` installs "
    "it as root with apt-get; PyPI has no Chromium build)"))
def test_report_in_headless_chromium(run_dir):
    page = build_html(run_dir)
    exe = _chromium()
    # no background networking: this machine's closed network refuses its connections
    common = [exe, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
              "--v=0", "--virtual-time-budget=5000", "--disable-quic", "--no-first-run",
              "--disable-background-networking", "--disable-component-update", "--disable-sync",
              f"--user-data-dir={run_dir / 'chromium-profile'}"]
    dom = subprocess.run([*common, "--dump-dom", page.as_uri()], capture_output=True,
                         text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert 'data-loaded="1"' in dom.stdout
    sizes = re.findall(r'data-size="(\d+)x(\d+)"', dom.stdout)
    assert len(sizes) == 3 and all(int(w) > 0 and int(h) > 0 for w, h in sizes)
    assert "Uncaught" not in dom.stderr and "CONSOLE(" not in dom.stderr
    shot = run_dir / "report.png"
    subprocess.run([*common, f"--screenshot={shot}", "--window-size=1200,2000",
                    page.as_uri()], capture_output=True, timeout=120, check=True)
    assert shot.stat().st_size > 0
