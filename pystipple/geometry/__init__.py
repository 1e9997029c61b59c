"""Triangle meshes free of GL: arrays, mesh files, components, draw order, cluster culling, surface error."""
