"""Baselines to compare BrainNav with: MapGPT, an oracle on the shortest path, a random walk."""
