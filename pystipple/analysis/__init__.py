"""Measurements over frame sequences: coherence metrics and animations."""
