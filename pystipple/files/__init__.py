"""Files written all-or-nothing, and the on-disk cache that every layer keeping results uses."""
