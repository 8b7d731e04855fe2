"""Sub-commands that live in their own modules: each entry registers a parser."""
REGISTRY = []
