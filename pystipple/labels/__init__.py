"""Labels: the names of the drawn structures in the picture's margins, with leader lines to
visible points on them, placed without overlaps or crossings, kept steady in motion, and
drawn into every output.  ``placement`` and ``motion`` are GL-free; ``layout`` draws the id
pass: ``from pystipple.labels.layout import label_layout`` (the library API)."""

from .font import LabelFont
from .placement import Label, LabelLayout, LabelRequest, Spacing, place_labels

__all__ = ["Label", "LabelFont", "LabelLayout", "LabelRequest", "Spacing", "place_labels"]
