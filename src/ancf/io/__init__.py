"""Output files, always written atomically."""
