"""Labels: the names of the drawn structures in the picture's margins, with leader lines to
visible points on them, placed without overlaps or crossings, kept steady in motion, and
drawn into every output.  Here the GL-free part: ``placement``, ``motion`` and the ``font``;
``output.labels`` draws the id pass and holds the library API (``label_layout``)."""

from .font import LabelFont
from .placement import Label, LabelLayout, LabelRequest, Spacing, place_labels

__all__ = ["Label", "LabelFont", "LabelLayout", "LabelRequest", "Spacing", "place_labels"]
