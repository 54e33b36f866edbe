"""Ship the book's own source with it: ``_downloads/graspnb-source.tar.gz`` in the HTML.

The project has no public address to link to, so the front page links to the repository as
the book was built from it: the package, the chapters, the tests and the examples, from
``git archive`` of the commit checked out (the files git tracks, nothing of a work tree's
venv or build). Outside a git checkout the archive is not made and the front page says so.
The substitution ``{{ source }}`` on the front page names the file and the commit.

With ``GRASPNB_REPOSITORY_URL`` set when the book is built (a GitHub, GitLab or Bitbucket
address), the theme's repository button points there as well.
"""

import os
import subprocess
from pathlib import Path
from urllib.parse import urlparse

from sphinx.errors import ExtensionError

ARCHIVE = "graspnb-source.tar.gz"
#: Hosts the theme's repository button links to.
PROVIDERS = ("github", "gitlab", "bitbucket")


def _run(folder, *args):
    """The output of ``git -C folder ARGS`` (bytes), or None where git fails or is absent."""
    try:
        done = subprocess.run(["git", "-C", str(folder), *args], capture_output=True,
                              timeout=60, check=True)
    except (OSError, subprocess.SubprocessError):
        return None
    return done.stdout


def _git(root, *args):
    """git run from the work tree's top folder (git archive refuses an untracked one)."""
    top = _run(root, "rev-parse", "--show-toplevel")
    return None if top is None else _run(top.decode().strip(), *args)


def _describe(root) -> tuple:
    """``(commit, words)``: the short commit (None outside git) and how the page names it."""
    commit = _git(root, "rev-parse", "--short=12", "HEAD")
    if commit is None:
        return None, ("not included: this copy of the book was built outside a git checkout "
                      "of its repository")
    commit = commit.decode().strip()
    dirty = bool((_git(root, "status", "--porcelain", "--untracked-files=no") or b"").strip())
    extra = " (the work tree had changes not committed: the archive holds the commit)" \
        if dirty else ""
    link = f'<a href="../_downloads/{ARCHIVE}" download>{ARCHIVE}</a>'
    return commit, f"{link}, commit {commit}{extra}"


def _configure(app, config):
    root = Path(app.confdir)
    commit, words = _describe(root)
    app.env_source_commit = commit
    config.myst_substitutions = {**(config.myst_substitutions or {}), "source": words}
    url = os.environ.get("GRASPNB_REPOSITORY_URL", "").strip()
    if url:
        host = urlparse(url).netloc.lower()
        provider = next((p for p in PROVIDERS if p in host), None)
        if provider is None or urlparse(url).scheme not in ("http", "https"):
            raise ExtensionError(f"GRASPNB_REPOSITORY_URL must be the http(s) address of a "
                                 f"repository on {', '.join(PROVIDERS)} (the hosts the "
                                 f"theme's button knows), got {url!r}")
        options = dict(config.html_theme_options or {})
        options.update(repository_url=url, repository_provider=provider,
                       use_repository_button=True)
        config.html_theme_options = options


def _archive(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    if getattr(app, "env_source_commit", None) is None:
        return
    data = _git(Path(app.confdir), "archive", "--format=tar.gz", "--prefix=graspnb/", "HEAD")
    if data is None:  # pragma: no cover - git answered rev-parse a moment ago
        return
    out = Path(app.outdir) / "_downloads" / ARCHIVE
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)


def setup(app):
    app.connect("config-inited", _configure)
    app.connect("build-finished", _archive)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
