"""Sphinx configuration of roadload's documentation: built offline, warnings are errors (.ci/run).

``python -m sphinx -W -b html docs <out>`` builds it. The API pages are written here, before the build, from each
package's ``__all__`` (so the reference lists exactly the public surface); the validation page's table of checks
is read from the tests' docstrings by the ``_validation_page`` extension.
"""

from __future__ import annotations

import importlib
import shutil
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
sys.path.insert(0, str(HERE))

import roadload  # noqa: E402

project = "roadload"
author = "the roadload contributors"
copyright = "the roadload contributors, Apache License 2.0"
release = roadload.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "_validation_page",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build"]
templates_path = ["_templates"]

# offline: no intersphinx, no remote theme, fonts or scripts (MathJax is loaded by the reader's browser only
# on pages with maths; the build itself fetches nothing)
html_theme = "alabaster"
html_static_path = []
html_theme_options = {"description": "Suspension road loads, durability and ride comfort", "fixed_sidebar": True}
html_title = f"roadload {release}"

autosummary_generate = True
autodoc_typehints = "none"           # the numpydoc Parameters sections carry the types and units
numpydoc_show_class_members = False  # each class page lists its methods once (autosummary template)
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
myst_heading_anchors = 3
nitpicky = True  # every cross-reference resolves
suppress_warnings = ["myst.header"]

PACKAGES = ("signals", "road", "tyre", "vehicle", "vehicle.quarter_car", "mbs", "suspension", "fatigue",
            "comfort", "fe", "car", "models", "models.wheel_loader", "study", "report", "jobs")


def write_api_pages() -> None:
    """One page per package: its docstring and an autosummary table of its ``__all__``."""
    api = HERE / "api"
    shutil.rmtree(api, ignore_errors=True)  # no page of a name that left __all__ survives
    api.mkdir()
    toc = []
    # a name re-exported by a parent (vehicle re-exports vehicle.quarter_car) is documented once, in its sub-package
    owner = {}
    for name in PACKAGES:
        module = importlib.import_module(f"roadload.{name}")
        for n in getattr(module, "__all__", []):
            owner[id(getattr(module, n))] = name
    for name in PACKAGES:
        module = importlib.import_module(f"roadload.{name}")
        exported = [n for n in getattr(module, "__all__", [])
                    if not isinstance(getattr(module, n), type(roadload))  # sub-packages get their own page
                    and owner[id(getattr(module, n))] == name]
        title = f"roadload.{name}"
        lines = [title, "=" * len(title), "", f".. automodule:: roadload.{name}", "   :no-members:", ""]
        if exported:
            lines += [".. currentmodule:: roadload." + name, "", ".. autosummary::", "   :toctree: generated",
                      "   :template: autosummary/public.rst", "", *(f"   {n}" for n in exported), ""]
        text = "\n".join(lines)
        (api / f"{name}.rst").write_text(text)
        toc.append(f"   {name}")
    errors = ["roadload.errors", "===============", "", ".. automodule:: roadload.errors", "   :members:",
              "   :show-inheritance:", ""]
    (api / "errors.rst").write_text("\n".join(errors))
    toc.append("   errors")
    index = ["API reference", "=============", "",
             "Each package's public names (its ``__all__``); implementation modules are private.", "",
             ".. toctree::", "   :maxdepth: 1", "", *toc, ""]
    (api / "index.rst").write_text("\n".join(index))


write_api_pages()
