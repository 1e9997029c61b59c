"""Files written all-or-nothing, the on-disk cache that every layer keeping results uses, the
formats read and written, and the progress bars on stderr."""
