"""Test configuration: property-based tests are reproducible on CI.

Locally, hypothesis draws new examples on every run (and remembers failures in
``.hypothesis/``); on CI (``CI`` set) it draws a fixed sequence, so a landing is
never decided by a lucky or unlucky draw.  Failures found locally are added to the
tests as explicit ``@example`` cases.
"""

from __future__ import annotations

import os

from hypothesis import settings

settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
