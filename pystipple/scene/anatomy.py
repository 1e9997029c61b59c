"""What a label's name says it is: its body system and the group it joins in a large label
set, for the starter scene's styles and groups.

The systems follow TotalSegmentator's own split of its ``total`` task into parts (organs,
vertebrae, cardiac = heart and vessels, muscles, ribs = ribs, sternum and costal
cartilages), with the vessels split into arteries and veins and the bones of the
``muscles`` part counted as bones.  TotalSegmentator's class names are matched by the
words they are made of (``vertebrae_L1``, ``rib_left_3``, ``iliac_vena_right``,
``gluteus_maximus_left``), and so are the names other atlases and tools use (``Left
kidney``, ``A. carotis``, ``Psoas major``).  A name no rule knows is an organ.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

# Findings: the starter scene's focus (shaded).
FOCUS = re.compile(r"tumou?r|lesion|nodule|metasta|cancer|carcinom|neoplas|cyst|"
                   r"ha?emorrhage|bleed|infiltrat", re.IGNORECASE)
ARTERY = re.compile(r"arter|aort|carotid|coronar|subclavian|brachiocephalic_trunk|"
                    r"brachiocephalic trunk|celiac|coeliac", re.IGNORECASE)
VEIN = re.compile(r"vein|vena\b|vena_|venae|venous|jugular|sinus_sagittal", re.IGNORECASE)
VESSEL = re.compile(r"vessel|vascula", re.IGNORECASE)
VERTEBRAE = re.compile(r"vertebra|sacrum|coccyx|intervertebral|^[CTLS]\d{1,2}$",
                       re.IGNORECASE)
RIB_CAGE = re.compile(r"(^|[_\s-])ribs?([_\s-]|$)|costal|sternum", re.IGNORECASE)
BONE = re.compile(r"bone|skull|cranium|femur|humerus|scapula|clavic|(^|[_\s-])hip([_\s-]|$)|"
                  r"pelvi|ilium|ischium|pubis|tibia|fibula|patella|radius|ulna|carpal|tarsal|"
                  r"phalang|mandible|maxilla|hyoid|zygomatic|styloid|cartilage",
                  re.IGNORECASE)
MUSCLE = re.compile(r"muscle|musculus|gluteus|gluteal|autochthon|psoas|iliacus|"
                    r"sternocleidomastoid|trapezius|masseter|temporalis|pterygoid|scalene|"
                    r"platysma|deltoid|pectoralis|levator|constrictor|digastric|supraspinatus|"
                    r"infraspinatus|subscapularis|teres|triceps|biceps|quadriceps|sartorius|"
                    r"serratus|latissimus|erector|multifidus|sterno_thyroid|thyrohyoid|"
                    r"prevertebral|thigh_.*compartment|coracobrach", re.IGNORECASE)
BODY = re.compile(r"^body|skin|soft[_\s]tissue|subcutaneous|(^|_)fat$|_fat_|torso_fat|^face$",
                  re.IGNORECASE)

# A system's group in a large label set, and the order groups are written in.
SYSTEM_GROUPS = {"artery": "arteries", "vein": "veins", "vessel": "vessels",
                 "muscle": "muscles"}
BONE_GROUPS = ("vertebrae", "rib cage", "bones")
SYSTEMS = ("focus", "organ", "artery", "vein", "vessel", "bone", "muscle", "body")


@dataclass(frozen=True)
class Anatomy:
    """A label's body ``system`` (one of SYSTEMS) and, for systems grouped as a whole in
    a large label set, its ``group`` (``"arteries"``, ``"rib cage"``, ...; None: grouped
    with names that differ from its own only by side or number)."""

    system: str
    group: str | None = None


def anatomy(name: str) -> Anatomy:
    """What ``name`` (a label's name) says it is."""
    if FOCUS.search(name):
        return Anatomy("focus")
    if BODY.search(name):
        return Anatomy("body")
    if ARTERY.search(name):
        return Anatomy("artery", SYSTEM_GROUPS["artery"])
    if VEIN.search(name):
        return Anatomy("vein", SYSTEM_GROUPS["vein"])
    if VESSEL.search(name):
        return Anatomy("vessel", SYSTEM_GROUPS["vessel"])
    if MUSCLE.search(name):
        return Anatomy("muscle", SYSTEM_GROUPS["muscle"])
    if VERTEBRAE.search(name):
        return Anatomy("bone", "vertebrae")
    if RIB_CAGE.search(name):
        return Anatomy("bone", "rib cage")
    if BONE.search(name):
        return Anatomy("bone", "bones")
    return Anatomy("organ")


# Colours for labels whose file records none: the usual ones of anatomical illustration
# for the common organs (matched by word), red arteries, blue veins, ivory bone, muted
# muscle; other organs take distinct hues from the palette.
SYSTEM_COLORS = {"artery": (0.85, 0.15, 0.15), "vein": (0.2, 0.35, 0.85),
                 "vessel": (0.75, 0.2, 0.45), "bone": (0.93, 0.9, 0.8),
                 "muscle": (0.75, 0.42, 0.38), "body": (0.92, 0.8, 0.7),
                 "focus": (0.95, 0.8, 0.15)}
ORGAN_COLORS = (
    (re.compile(r"liver|hepat", re.I), (0.72, 0.35, 0.25)),
    (re.compile(r"spleen|splen", re.I), (0.6, 0.3, 0.5)),
    (re.compile(r"kidney|renal", re.I), (0.8, 0.45, 0.3)),
    (re.compile(r"adrenal", re.I), (0.9, 0.7, 0.3)),
    (re.compile(r"lung|pulmo", re.I), (0.55, 0.7, 0.9)),
    (re.compile(r"heart|cardi|atri|ventricle_(left|right)", re.I), (0.8, 0.3, 0.3)),
    (re.compile(r"stomach|gastr", re.I), (0.9, 0.65, 0.55)),
    (re.compile(r"bowel|intestin|duoden|jejun|ileum", re.I), (0.92, 0.72, 0.6)),
    (re.compile(r"colon|rectum$|sigmoid|caecum|cecum", re.I), (0.85, 0.6, 0.45)),
    (re.compile(r"pancrea", re.I), (0.95, 0.8, 0.45)),
    (re.compile(r"gall", re.I), (0.35, 0.65, 0.3)),
    (re.compile(r"bladder", re.I), (0.9, 0.85, 0.4)),
    (re.compile(r"esophag|oesophag", re.I), (0.85, 0.55, 0.5)),
    (re.compile(r"trachea|bronch|larynx|airway", re.I), (0.6, 0.8, 0.85)),
    (re.compile(r"thyroid|parathyroid", re.I), (0.8, 0.35, 0.45)),
    (re.compile(r"prostate|uterus|ovar", re.I), (0.75, 0.45, 0.6)),
    (re.compile(r"spinal|cord|nerve", re.I), (0.95, 0.85, 0.35)),
    (re.compile(r"^brain$", re.I), (0.9, 0.75, 0.7)),
    (re.compile(r"gland", re.I), (0.85, 0.65, 0.3)),
    (re.compile(r"lymph", re.I), (0.55, 0.75, 0.35)),
)


def usual_color(name: str, system: str) -> tuple[float, float, float] | None:
    """The illustration colour for ``name`` of ``system``, or None (use the palette)."""
    if system == "organ":
        for pattern, color in ORGAN_COLORS:
            if pattern.search(name):
                return color
        return None
    return SYSTEM_COLORS.get(system) if system != "focus" else None
