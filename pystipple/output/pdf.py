"""PDF stipples, written directly: one page, dots as round-capped zero-length strokes, lines
as stroked paths above them.

A zero-length stroke with round caps is a filled disc of the line width's
diameter (PDF 1.7, 8.5.3.2), so a dot costs one short "x y m x y l S"
instead of four Bezier curves.  Dots are sorted by diameter and opacity so
the width and the graphics state change rarely.  The underlay is an RGB
image XObject beneath the dots, of the rectangle where it differs from the
background (filled beneath it).  Streams are Flate-compressed.
"""

import zlib

import numpy as np

from .. import __version__
from ..files.atomic import atomic_output
from .number_text import decimal_fields, joined

PX_PER_INCH_DEFAULT = 72.0  # one pixel per point when no print size is set
# zlib level of the underlay image: at 2048 px (liver) level 6 took 0.19 s for 0.87 MB,
# level 1 0.09 s for 1.11 MB
IMAGE_COMPRESSION = 1


def pdf_string(text):
    """A PDF text string: literal when ASCII, else UTF-16BE with a byte-order mark (hex)."""
    text = str(text)
    if all(32 <= ord(c) < 127 for c in text):
        return "(" + text.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)") + ")"
    return "<FEFF" + text.encode("utf-16-be").hex().upper() + ">"


def page_size_points(stipples):
    if stipples.physical_size_mm:
        return tuple(72.0 * v / 25.4 for v in stipples.physical_size_mm)
    return tuple(72.0 * v / PX_PER_INCH_DEFAULT for v in (stipples.width, stipples.height))


def content_stream(stipples, opacity_names):
    """The page's drawing operators (pixel units, y down, via one flipping matrix)."""
    w, h = stipples.width, stipples.height
    pw, ph = page_size_points(stipples)
    out = [f"{pw / w:.6f} 0 0 {-ph / h:.6f} 0 {ph:.4f} cm"]
    r, g, b = stipples.background
    out.append(f"{r:g} {g:g} {b:g} rg 0 0 {w} {h} re f")
    if stipples.underlay is not None:  # the image fills the unit square: flip it in y
        (left, top), (ih, iw) = stipples.underlay_origin, stipples.underlay.shape[:2]
        out.append(f"q {iw} 0 0 {-ih} {left} {top + ih} cm /Underlay Do Q")
    out.append("0 0 0 RG 1 J")
    for dots in stipples.structures:
        if not len(dots):
            continue
        out.append(f"% {dots.name}".replace("\n", " "))
        diameter = np.round(2.0 * dots.radius, 2)
        order = np.lexsort((diameter, -dots.opacity))
        x, y = dots.x[order], dots.y[order]
        d, a = diameter[order], dots.opacity[order]
        # runs of one opacity and one width: set them once, then every dot of the run
        change = np.flatnonzero(np.r_[True, (d[1:] != d[:-1]) | (a[1:] != a[:-1])])
        ends = np.r_[change[1:], len(d)]
        last_a = None
        for s, e in zip(change.tolist(), ends.tolist()):
            if a[s] != last_a:
                out.append(f"/{opacity_names[float(a[s])]} gs")
                last_a = a[s]
            out.append(f"{d[s]:.2f} w")
            px, py = decimal_fields(x[s:e], 1), decimal_fields(y[s:e], 1)
            out.append(joined([px, b" ", py, b" m ", px, b" ", py, b" l S\n"], e - s)
                       .decode("ascii")[:-1])
    for lines in stipples.lines:  # over every dot, as the line pass draws them
        r, g, b = lines.color
        out.append(f"% {lines.name} lines".replace("\n", " "))
        out.append(f"q {r:g} {g:g} {b:g} RG {lines.width:g} w 1 J 1 j")
        last_a = None
        for points, closed, opacity in zip(lines.paths, lines.closed, lines.opacity):
            if opacity != last_a:
                out.append(f"/{opacity_names[float(opacity)]} gs")
                last_a = opacity
            xy = [f"{x:.2f} {y:.2f}" for x, y in np.asarray(points, dtype=np.float64).tolist()]
            out.append(f"{xy[0]} m " + " l ".join(xy[1:]) + (" l s" if closed else " l S"))
        out.append("Q")
    if stipples.labels:  # over everything
        out.extend(label_operators(stipples.labels, opacity_names))
    return ("\n".join(out) + "\n").encode("latin-1")


def win_ansi(text):
    """``text`` as the bytes of a WinAnsi-encoded font, in a PDF literal string; what the
    bundled font cannot show becomes '?'."""
    data = str(text).encode("cp1252", errors="replace")
    body = "".join(chr(b) if 32 <= b < 127 and chr(b) not in "\\()" else f"\\{b:03o}"
                   for b in data)
    return f"({body})"


def label_operators(labels, opacity_names):
    """The labels' leaders (stroked lines, a round-capped dot on the anchor) and texts (the
    embedded font /L1, flipped upright in the page's y-down pixel space)."""
    from .label_drawing import INK, anchor_radius, baseline, leader_width

    font = labels.font
    r, g, b = (c / 255.0 for c in INK)
    out = ["% labels", f"q {r:.4g} {g:.4g} {b:.4g} RG {r:.4g} {g:.4g} {b:.4g} rg 1 J"]
    width, dot = leader_width(font), 2.0 * anchor_radius(font)
    for label in list(labels.layout.labels) + list(labels.layout.key):
        opacity = float(getattr(label, "opacity", 1.0))
        out.append(f"/{opacity_names[opacity]} gs")
        if hasattr(label, "leader"):
            (sx, sy), (ax, ay) = label.leader
            out.append(f"{width:.3g} w {sx:.2f} {sy:.2f} m {ax:.2f} {ay:.2f} l S "
                       f"{dot:.3g} w {ax:.2f} {ay:.2f} m {ax:.2f} {ay:.2f} l S")
        out.append(f"BT /L1 {font.pixels} Tf 1 0 0 -1 {label.box_px[0]:.2f} "
                   f"{baseline(label.box_px[1], font):.2f} Tm {win_ansi(label.text)} Tj ET")
    out.append("Q")
    return out


FIRST_CHAR, LAST_CHAR = 32, 255


def font_objects(font, add):
    """Add the bundled TrueType font (embedded whole, WinAnsi-encoded) to a PDF; returns
    the font dictionary's object number."""
    metrics = font.design_metrics()
    raw = font.font_bytes()
    data = zlib.compress(raw, 6)
    file_number = add(f"<< /Length {len(data)} /Length1 {len(raw)} /Filter /FlateDecode >>\n"
                      "stream\n".encode("latin-1") + data + b"\nendstream")
    name = font.family.replace(" ", "") + "-Regular"
    descriptor = add(f"<< /Type /FontDescriptor /FontName /{name} /Flags 32 "
                     f"/FontBBox [{' '.join(map(str, metrics['box']))}] /ItalicAngle 0 "
                     f"/Ascent {metrics['ascent']} /Descent {metrics['descent']} "
                     f"/CapHeight {metrics['cap_height']} /StemV 80 "
                     f"/FontFile2 {file_number} 0 R >>")
    chars = bytes(range(FIRST_CHAR, LAST_CHAR + 1)).decode("cp1252", errors="replace")
    widths = " ".join(f"{font.advance(c):.0f}" for c in chars)
    return add(f"<< /Type /Font /Subtype /TrueType /BaseFont /{name} "
               f"/FirstChar {FIRST_CHAR} /LastChar {LAST_CHAR} /Widths [{widths}] "
               f"/Encoding /WinAnsiEncoding /FontDescriptor {descriptor} 0 R >>")


def pdf_bytes(stipples):
    opacities = sorted(set(np.unique(np.concatenate(
        [np.asarray(s.opacity, dtype=np.float64) for s in stipples.structures + stipples.lines]
        + [np.ones(1)]
        + [np.asarray([a.opacity for a in (stipples.labels.layout.labels
                                          if stipples.labels else ())], dtype=np.float64)]
        )).tolist()))
    opacity_names = {a: f"A{i}" for i, a in enumerate(opacities)}
    pw, ph = page_size_points(stipples)
    content = zlib.compress(content_stream(stipples, opacity_names), 6)
    meta = stipples.metadata
    objects = []  # (number, bytes) in order; numbers start at 1

    def add(body):
        objects.append(body if isinstance(body, bytes) else body.encode("latin-1"))
        return len(objects)

    catalog = add("")  # filled in below once the page number is known
    pages = add("")
    states = " ".join(f"/{n} << /Type /ExtGState /CA {a:g} /ca {a:g} >>"
                      for a, n in opacity_names.items())
    xobjects = ""
    if stipples.underlay is not None:
        image = np.ascontiguousarray(stipples.underlay[..., :3], dtype=np.uint8)
        data = zlib.compress(image.tobytes(), IMAGE_COMPRESSION)
        im = add(f"<< /Type /XObject /Subtype /Image /Width {image.shape[1]} "
                 f"/Height {image.shape[0]} /ColorSpace /DeviceRGB /BitsPerComponent 8 "
                 f"/Interpolate false /Filter /FlateDecode /Length {len(data)} >>\nstream\n"
                 .encode("latin-1") + data + b"\nendstream")
        xobjects = f"/XObject << /Underlay {im} 0 R >>"
    fonts = f"/Font << /L1 {font_objects(stipples.labels.font, add)} 0 R >>" \
        if stipples.labels else ""
    stream = add(f"<< /Length {len(content)} /Filter /FlateDecode >>\nstream\n".encode("latin-1")
                 + content + b"\nendstream")
    page = add(f"<< /Type /Page /Parent {pages} 0 R /MediaBox [0 0 {pw:.4f} {ph:.4f}] "
               f"/Resources << /ExtGState << {states} >> {xobjects} {fonts} >> /Contents {stream} 0 R >>")
    info = add(f"<< /Title {pdf_string(meta.get('Title', ''))} "
               f"/Subject {pdf_string(meta.get('Command', ''))} "
               f"/Creator {pdf_string(meta.get('Command', ''))} "
               f"/Producer {pdf_string(meta.get('Software', f'pystipple {__version__}'))} >>")
    objects[catalog - 1] = f"<< /Type /Catalog /Pages {pages} 0 R >>".encode("latin-1")
    objects[pages - 1] = f"<< /Type /Pages /Kids [{page} 0 R] /Count 1 >>".encode("latin-1")
    out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
    offsets = []
    for number, body in enumerate(objects, start=1):
        offsets.append(len(out))
        out += f"{number} 0 obj\n".encode("latin-1") + body + b"\nendobj\n"
    xref = len(out)
    out += f"xref\n0 {len(objects) + 1}\n0000000000 65535 f \n".encode("latin-1")
    out += "".join(f"{o:010d} 00000 n \n" for o in offsets).encode("latin-1")
    out += (f"trailer\n<< /Size {len(objects) + 1} /Root {catalog} 0 R /Info {info} 0 R >>\n"
            f"startxref\n{xref}\n%%EOF\n").encode("latin-1")
    return bytes(out)


def write_pdf(path, stipples):
    """Write ``stipples`` as a one-page PDF, atomically."""
    data = pdf_bytes(stipples)
    with atomic_output(path) as tmp:
        tmp.write_bytes(data)
    return path
