"""Scene files: the model, loading and validation, building the surfaces, and turning a scene into a renderer."""
