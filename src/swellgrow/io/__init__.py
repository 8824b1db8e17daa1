"""Writing results to disk (no physics here)."""
