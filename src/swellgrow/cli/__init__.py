"""The ``swellgrow`` command line (no physics here: it parses, calls and prints)."""
