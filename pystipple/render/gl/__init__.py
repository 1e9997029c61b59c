"""The only code that imports OpenGL: context, per-context resources, programs, mapper, renderer, window."""
