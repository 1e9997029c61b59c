"""Tone textures: the texture itself, its generators and its quality metrics."""
