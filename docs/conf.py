"""Sphinx configuration: API reference from numpydoc docstrings, Markdown pages (MyST), offline."""

project = "swellgrow"
author = "swellgrow developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
html_theme = "alabaster"
exclude_patterns = ["_build"]
