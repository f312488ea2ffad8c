"""Command-line interface: thin wrappers around the studies; no physics here."""
