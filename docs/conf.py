"""Sphinx configuration: API reference from numpydoc docstrings (built offline)."""

project = "swellgrow"
author = "swellgrow developers"
extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
autodoc_typehints = "description"
html_theme = "alabaster"
exclude_patterns = ["_build"]
