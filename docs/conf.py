"""Sphinx configuration of the seatrig documentation site.

Build (what .ci/run does): ``pip install ".[docs]"`` and
``sphinx-build -W --keep-going -n -b html docs docs/_build/html``.
"""

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # _gallery (the example runs' arguments and figure scraper)

import seatrig  # noqa: E402

project = "seatrig"
author = "the seatrig developers"
copyright = "seatrig developers; model after Maciejewski et al. 2017 (CC-BY 4.0)"
release = version = seatrig.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "examples/*.ipynb", "examples/*.py", "examples/*.zip"]
myst_heading_anchors = 3

# The API reference: autodoc of each module's public names (its __all__), docstrings in
# numpydoc form. Types the docs cannot link offline (no intersphinx inventories: the build
# runs without a network) are not nitpicked; every reference inside seatrig must resolve.
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "signature"
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
# Docstrings write code in single backticks (`tfe`): show it as code, not as titles.
default_role = "literal"
# ... and absolute values as |u|: not substitutions (the API page is reStructuredText).
rst_prolog = "\n".join(f".. |{name}| replace:: \\|{name}\\|" for name in
                       ("u", "w", "F", "F_c", "F_fk", "a_w(t)", "x", "v", "a", "a_w", "F_f", "q1"))
numpydoc_validation_checks = set()
nitpick_ignore_regex = [
    ("py:.*", r"(numpy|np|scipy|mujoco|matplotlib|pathlib|concurrent|collections|typing|dataclasses|"
              r"datetime|os|io|enum|argparse|logging|abc|cma|moarchiving|comocma|dask|distributed)(\..*)?"),
    ("py:class", r"(ndarray|Path|NDArray|ArrayLike|Callable|Iterable|Iterator|Sequence|Mapping|Any|Executor|Future)"),
    # numpydoc splits a dataclass field's type such as dict[str, float] at its comma
    ("py:class", r"(dict|list|tuple|set)\[.*"),
    # internal types that public signatures name; not part of the documented API
    ("py:class", r"seatrig\.(simulation\.(CriteriaRun|RecordTime)|evaluation\.ExcitationRef)"),
]

sphinx_gallery_conf = {
    "examples_dirs": ["../scripts"],
    "gallery_dirs": ["examples"],
    # only these scripts are examples (the others in scripts/ are development tools)
    "ignore_pattern": r"^(?!.*(simulate_nominal|sweep_design_variable|run_measured_csv)\.py$)",
    "filename_pattern": r"\.py$",   # every example runs when the docs are built
    "reset_argv": "_gallery.reset_argv",
    "image_scrapers": ("matplotlib", "_gallery.written_figures"),
    "download_all_examples": False,
    "remove_config_comments": True,
    "write_computation_times": False,
}

html_theme = "pydata_sphinx_theme"
html_title = f"seatrig {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_sidebars = {"index": [], "changelog": []}
html_show_sourcelink = False
