"""Volumes to surfaces: marching cubes, smoothing, decimation and the on-disk surface cache."""
