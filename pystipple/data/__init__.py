"""Data shipped with the package: the default tone texture and its generation record."""
