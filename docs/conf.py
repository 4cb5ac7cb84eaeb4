"""Sphinx configuration of the inerter documentation.

Build: ``pip install ".[docs]" && sphinx-build -W -b html docs docs/_build/html``.
Sphinx with numpydoc (the docstrings are numpydoc-style) and sphinx-gallery (the
``examples/`` scripts are run and their figures shown), the same stack as scipy and
python-control, so a user of those finds the layout familiar.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

import inerter

project = "inerter"
author = "inerter developers"
copyright = "2026, inerter developers"
release = version = inerter.__version__ if hasattr(inerter, "__version__") else "0.1.0"

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
    "inerter_docs",
]

root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "auto_examples/*.md5",
                    "auto_examples/*.py", "auto_examples/*.ipynb", "auto_examples/*.zip"]
templates_path = []
default_role = "code"

# ---- API reference
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False,
                           "member-order": "bysource"}
autodoc_typehints = "none"   # (the docstrings state types and units)
autosummary_generate = False
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()
numpydoc_xref_param_type = False

# ---- the gallery (examples/ run at build time; their figures are the pages' images)
sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
    "plot_gallery": os.environ.get("INERTER_DOCS_GALLERY", "True"),
    "show_memory": False,
    "min_reported_time": 1,
}

# ---- HTML
html_theme = "pydata_sphinx_theme"
html_title = "inerter"
html_static_path = []
html_theme_options = {
    "navigation_with_keys": False,
    "show_prev_next": True,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": [],
}
html_show_sourcelink = False
html_last_updated_fmt = None
