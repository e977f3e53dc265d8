"""The Prefrontal Decision Center: reading instructions and choosing actions."""
