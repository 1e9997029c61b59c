"""What a label of a segmentation is called: its name, and optionally its colour and role.

Label tables, segmentation readers and data sets all make these; they live here, below all of
them, so that none imports another for the type.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class LabelInfo:
    """One row of a label table: id -> name, and optionally colour and role.

    Parameters
    ----------
    name : str
        The structure's name (``"liver"``).
    color : tuple of 3 float in [0, 1], optional
        Its colour as red, green, blue; None where the table gives none.
    role : str, optional
        ``"focus"`` or ``"context"`` where the source says; None otherwise.
    system : str, optional
        A body system the file states (a structure set's EXTERNAL is the body), which helps
        a starter scene draw it; None otherwise.
    meaning : str, optional
        A coded description (a SEG segment's property type); None otherwise.

    Examples
    --------
    >>> from pystipple.volumes.labels import LabelInfo
    >>> LabelInfo("liver", (0.8, 0.4, 0.3)).name
    'liver'
    """

    name: str
    color: tuple[float, ...] | None = None
    role: str | None = None
    system: str | None = None
    meaning: str | None = None
