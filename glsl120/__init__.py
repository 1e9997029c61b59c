"""GLSL 1.20 shader sources of pystipple (package data)."""
