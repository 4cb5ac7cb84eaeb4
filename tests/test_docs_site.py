"""The documentation runs as written (issue 20): every row of the README's command table
from an empty folder, every ``python`` block of the documentation's pages, every gallery
script; and the built site renders in a real browser (headless Chromium, where one is
installed)."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
EXAMPLES = ROOT / "examples"
SHARED = ROOT.parent / "shared" / "data" / "mr-damper"
#: files a row may name that the package does not ship, and where the test finds them
NOT_SHIPPED = {"ranran_50.csv": SHARED / "ranran_50.csv"}
OUTPUT_FLAGS = ("--output", "--timeseries", "--summary", "--report", "--plot")


def table_rows() -> list:
    """The commands of the README's table, in order (``\\|`` unescaped)."""
    rows = []
    for line in README.read_text().splitlines():
        m = re.match(r"^\| `(inerter [^`]*)` \|", line)
        if m:
            rows.append(m.group(1).replace("\\|", "|"))
    return rows


def _outputs(cmd: str) -> set:
    words = cmd.split()
    return {w2 for w1, w2 in zip(words, words[1:]) if w1 in OUTPUT_FLAGS}


def _inputs(cmd: str) -> set:
    """The files a row reads (named on its line and not among its own outputs)."""
    return {w for w in cmd.split()[2:]
            if re.fullmatch(r"[\w.-]+\.(csv|json)", w)} - _outputs(cmd)


def _env():
    env = dict(os.environ)
    env.setdefault("MPLBACKEND", "Agg")
    return env


def _sh(cmd: str, cwd: Path, timeout: float = 1800):
    return subprocess.run(["bash", "-c", cmd], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout, env=_env())


ROWS = table_rows()


def test_the_table_starts_by_copying_the_samples_and_every_input_is_made_before_it_is_read():
    assert ROWS[0] == "inerter samples --output ."
    from inerter.samples import SAMPLES

    made = set(SAMPLES) | set(NOT_SHIPPED)
    for cmd in ROWS:
        missing = _inputs(cmd) - made
        assert not missing, f"{cmd!r} reads {missing}, which no earlier row writes"
        made |= _outputs(cmd)


def _chain(index: int) -> list:
    """The earlier rows whose outputs row ``index`` reads (and theirs), in order."""
    chain, need = [], _inputs(ROWS[index])
    for earlier in reversed(ROWS[1:index]):
        if need & _outputs(earlier):
            chain.insert(0, earlier)
            need = (need - _outputs(earlier)) | _inputs(earlier)
    return chain


#: rows that are run anyway as the first steps of a later row's test
_IN_A_CHAIN = {r for i in range(1, len(ROWS)) for r in _chain(i)}


@pytest.mark.slow
@pytest.mark.parametrize("index", [i for i in range(1, len(ROWS)) if ROWS[i] not in _IN_A_CHAIN],
                         ids=lambda i: ROWS[i].split()[1] + str(i))
def test_every_readme_table_row_runs_as_written_from_an_empty_folder(index, tmp_path):
    """Row ``index`` in an empty folder after the table's first row (the samples), and
    after the earlier rows that write the files it reads (a row that another row reads
    from runs, and is checked, as a step of that row's test)."""
    cmd = ROWS[index]
    for name, source in NOT_SHIPPED.items():
        if name in cmd.split():
            if not source.exists():
                pytest.skip(f"{name} is not shipped and not beside the checkout ({source})")
            shutil.copy(source, tmp_path / name)
    for step in [ROWS[0], *_chain(index), cmd]:
        p = _sh(step, tmp_path)
        assert p.returncode == 0, f"{step}\n{p.stderr[-2000:]}"
        assert "Traceback" not in p.stderr
    for out in _outputs(cmd) - {"-"}:
        target = tmp_path / out
        assert target.exists() and (target.is_dir() or target.stat().st_size > 0), out


def _code_blocks(page: Path, language: str = "python") -> list:
    """The ``.. code-block:: LANGUAGE`` blocks of an RST page, dedented."""
    import textwrap

    lines, blocks, k = page.read_text().splitlines(), [], 0
    while k < len(lines):
        if lines[k].strip() == f".. code-block:: {language}":
            k += 1
            body = []
            while k < len(lines) and (not lines[k].strip() or lines[k].startswith("   ")):
                body.append(lines[k])
                k += 1
            blocks.append(textwrap.dedent("\n".join(body)).strip("\n"))
        else:
            k += 1
    return blocks


PAGES = sorted(p for p in DOCS.rglob("*.rst") if "_build" not in p.parts
               and "auto_examples" not in p.parts and _code_blocks(p))


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(DOCS)))
def test_every_python_block_of_the_docs_runs_as_written(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace = {"__name__": "__docs__"}
    for block in _code_blocks(page):
        exec(compile(block, f"{page.name}", "exec"), namespace)  # noqa: S102


SHELL_PAGES = sorted(p for p in (DOCS / "guide").glob("*.rst") if _code_blocks(p, "bash"))


@pytest.mark.slow
@pytest.mark.parametrize("page", SHELL_PAGES, ids=lambda p: p.stem)
def test_every_shell_block_of_the_guide_runs_as_written(page, tmp_path):
    """A guide page's ``bash`` blocks, in order, in one empty folder (as a reader types
    them): each command exits 0 and prints no traceback."""
    for block in _code_blocks(page, "bash"):
        p = _sh("set -e\n" + block, tmp_path)
        assert p.returncode == 0, f"{page.name}: {block}\n{p.stderr[-2000:]}"
        assert "Traceback" not in p.stderr


def test_the_guide_has_python_on_every_task_page():
    guide = sorted((DOCS / "guide").glob("*.rst"))
    assert len(guide) >= 9
    assert all(p in PAGES for p in guide if p.name != "index.rst"), \
        [p.name for p in guide if p not in PAGES and p.name != "index.rst"]


GALLERY = sorted(EXAMPLES.glob("plot_*.py"))


def test_the_gallery_has_the_examples_the_issue_names():
    names = {p.stem for p in GALLERY}
    assert len(names) >= 10
    for want in ("rig_figs_4_6", "fig8", "figs_9_12", "fig14", "own_network", "identify",
                 "ride", "frame", "sweep"):
        assert any(want in n for n in names), want


@pytest.mark.slow
@pytest.mark.parametrize("script", GALLERY, ids=lambda p: p.stem)
def test_every_gallery_script_runs_and_draws(script, tmp_path):
    """Each script as a user runs it (``python examples/plot_X.py`` from another folder),
    with ``plt.show`` counting the figures it would show."""
    probe = ("import runpy, sys, matplotlib; matplotlib.use('Agg');"
             "import matplotlib.pyplot as plt; shown = [];"
             "plt.show = lambda *a, **k: shown.append(len(plt.get_fignums()));"
             f"runpy.run_path({str(script)!r}, run_name='__main__');"
             "n = max(shown + [len(plt.get_fignums())]); print('FIGURES', n);"
             "sys.exit(0 if n else 3)")
    p = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, capture_output=True,
                       text=True, timeout=300, env=_env())
    assert p.returncode == 0, p.stderr[-2000:]
    assert not [f for f in tmp_path.iterdir()], "a gallery script wrote into the folder"


# ------------------------------------------------------------------ the built site
SITE = DOCS / "_build" / "html"
CHROMIUM = next((shutil.which(c) for c in ("chromium", "chromium-browser", "google-chrome")
                 if shutil.which(c)), None)


def _serve(folder: Path):
    """A static server on 127.0.0.1 that records every path asked and its status."""
    import functools
    import http.server
    import threading

    log = []

    class Handler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):  # (quiet)
            pass

        def send_response(self, code, message=None):
            log.append((self.path.split("?")[0], code))
            super().send_response(code, message)

    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Handler, directory=str(folder)))
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    return httpd, log


def _chromium(url: str, user_dir: Path, *extra) -> subprocess.CompletedProcess:
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={user_dir}", "--virtual-time-budget=5000",
         *extra, url], capture_output=True, text=True, timeout=120)


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium installed (apt-get install chromium)")
@pytest.mark.skipif(not (SITE / "index.html").exists(),
                    reason="the site is not built (sphinx-build -W -b html docs docs/_build/html)")
@pytest.mark.parametrize("page", ["index.html", "auto_examples/plot_rig_figs_4_6.html"])
def test_the_built_site_renders_in_a_browser(page, tmp_path):
    """The page as Chromium loads it: its DOM has the page's title, every image it shows
    was fetched with status 200 (and is a real picture), every link inside the site
    points to a page that exists, and the screenshot is not blank."""
    from html.parser import HTMLParser
    from urllib.parse import urljoin, urlparse

    import matplotlib.image as mpimg
    import numpy as np

    assert (SITE / page).exists(), page
    httpd, log = _serve(SITE)
    try:
        url = f"http://127.0.0.1:{httpd.server_address[1]}/{page}"
        dom = _chromium(url, tmp_path / "profile", "--dump-dom")
        assert dom.returncode == 0, dom.stderr[-1000:]
        shot = tmp_path / "page.png"
        p = _chromium(url, tmp_path / "profile2", f"--screenshot={shot}",
                      "--window-size=1280,900")
        assert p.returncode == 0 and shot.exists(), p.stderr[-1000:]
    finally:
        httpd.shutdown()

    class Links(HTMLParser):
        def __init__(self):
            super().__init__()
            self.images, self.links, self.title = [], [], ""
            self._in_title = False

        def handle_starttag(self, tag, attrs):
            a = dict(attrs)
            if tag == "img" and a.get("src"):
                self.images.append(a["src"])
            if tag == "a" and a.get("href"):
                self.links.append(a["href"])
            self._in_title = tag == "title"

        def handle_data(self, data):
            if self._in_title:
                self.title += data

    parsed = Links()
    parsed.feed(dom.stdout)
    assert "inerter" in parsed.title
    fetched = {path: code for path, code in log}
    local_images = [urlparse(urljoin(url, s)).path for s in parsed.images
                    if not s.startswith("data:") and urlparse(urljoin(url, s)).netloc
                    == urlparse(url).netloc]
    if page.startswith("auto_examples/"):
        assert local_images, "a gallery page shows its figures"
    for path in local_images:
        assert fetched.get(path) == 200, f"image {path}: {fetched.get(path)}"
        assert mpimg.imread(SITE / path.lstrip("/")).size > 0
    for href in parsed.links:
        target = urlparse(urljoin(url, href))
        if target.netloc != urlparse(url).netloc:
            continue
        file = SITE / target.path.lstrip("/")
        assert file.exists() or (file / "index.html").exists(), f"link {href} on {page}"
    img = mpimg.imread(shot)
    assert np.std(img[..., :3]) > 0.02, "the screenshot is blank"
