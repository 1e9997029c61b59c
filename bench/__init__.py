"""Benchmarks of pystipple against the paper's Table 1 and against peers."""
