"""SVG stipples: one <circle> per dot, one <g id=structure> per structure, and after them
one <g id=structure-lines> of <path>s per structure with silhouettes or feature lines.

Coordinates are image pixels (the viewBox); width and height carry the
print size in millimetres when one is set.  The underlay, where there is
one, is a PNG embedded as a data URI beneath the dots: only the rectangle
where it differs from the background, over a background rectangle.
"""

import base64
import io
import re
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from ..files.atomic import atomic_output
from .number_text import decimal_fields, joined

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
RDF_NS = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
DC_NS = "http://purl.org/dc/elements/1.1/"
# zlib level of the embedded underlay: at 2048 px (liver) level 6, Pillow's default,
# took 0.49 s for 0.80 MB, level 1 0.24 s for 1.03 MB (Pillow's filters; see png_bytes).
PNG_COMPRESSION = 1


def element_ids(names):
    """Valid, unique XML ids for structure names (spaces and symbols become '_')."""
    out, seen = [], set()
    for name in names:
        ident = re.sub(r"[^A-Za-z0-9_.-]", "_", name) or "structure"
        if not re.match(r"[A-Za-z_]", ident):
            ident = "_" + ident
        base, k = ident, 2
        while ident in seen:
            ident, k = f"{base}-{k}", k + 1
        seen.add(ident)
        out.append(ident)
    return out


def png_bytes(image, compress_level=PNG_COMPRESSION):
    """An RGB PNG of ``image``: filter "none" and zlib level 1, twice as fast as Pillow's
    adaptive filters at level 1 for 10 % more bytes (a 2048 px underlay: 0.06 s)."""
    from .png_stream import PNGStream

    buffer = io.BytesIO()
    png = PNGStream(buffer, image.shape[1], image.shape[0], level=compress_level)
    png.write_rows(np.ascontiguousarray(image))
    png.close()
    return buffer.getvalue()


def _hex(rgb):
    return "#" + "".join(f"{int(round(255 * c)):02x}" for c in rgb)


def circles(x, y, radius):
    """``<circle>`` elements, one a line, formatted a whole run at a time (no loop per dot)."""
    if len(x) == 0:
        return ""
    # radii take few values (pixel counts): format each once, "0.56" as ".56"
    values, which = np.unique(np.round(radius, 2), return_inverse=True)
    text, used = decimal_fields(values, 2, leading_zero=False)
    which = which.reshape(-1)
    return joined(['<circle cx="', decimal_fields(x, 1), '" cy="', decimal_fields(y, 1),
                   '" r="', (text[which], used[which]), '"/>\n'], len(x)).decode("ascii")


def svg_parts(stipples):
    """Yield the SVG document in pieces (dots are formatted a structure at a time)."""
    w, h = stipples.width, stipples.height
    if stipples.physical_size_mm:
        size = f'width="{stipples.physical_size_mm[0]:g}mm" height="{stipples.physical_size_mm[1]:g}mm"'
    else:
        size = f'width="{w}" height="{h}"'
    meta = stipples.metadata
    yield ('<?xml version="1.0" encoding="UTF-8"?>\n'
           f'<svg xmlns="{SVG_NS}" xmlns:xlink="{XLINK_NS}" version="1.1" {size} '
           f'viewBox="0 0 {w} {h}">\n')
    yield f"<title>{escape(meta.get('Title', ''))}</title>\n"
    yield (f'<metadata><rdf:RDF xmlns:rdf="{RDF_NS}" xmlns:dc="{DC_NS}"><rdf:Description'
           f" dc:title={quoteattr(meta.get('Title', ''))}"
           f" dc:source={quoteattr(meta.get('Command', ''))}"
           f" dc:creator={quoteattr(meta.get('Software', ''))}"
           "/></rdf:RDF></metadata>\n")
    yield f'<rect id="background" width="{w}" height="{h}" fill="{_hex(stipples.background)}"/>\n'
    if stipples.underlay is not None:  # only where it differs from the background
        (left, top), image = stipples.underlay_origin, stipples.underlay
        data = base64.b64encode(png_bytes(image)).decode("ascii")
        yield (f'<image id="underlay" x="{left}" y="{top}" width="{image.shape[1]}" '
               f'height="{image.shape[0]}" preserveAspectRatio="none" '
               f'image-rendering="optimizeSpeed" style="image-rendering:pixelated" '
               f'xlink:href="data:image/png;base64,{data}"/>\n')
    names = [s.name for s in stipples.structures]
    # the labels' ids first: the group is "labels" whatever the structures are called
    labels = ["labels", *(f"label-{a.name}" for a in stipples.labels.layout.labels)] \
        if stipples.labels else []
    idents = element_ids(labels + names + [f"{s.name}-lines" for s in stipples.lines])
    label_idents, idents = idents[:len(labels)], idents[len(labels):]
    for ident, dots in zip(idents, stipples.structures):
        yield f'<g id="{ident}" fill="#000">\n'
        for opacity in np.unique(dots.opacity)[::-1]:
            pick = dots.opacity == opacity
            if opacity < 1.0:
                yield f'<g fill-opacity="{opacity:g}">\n'
            yield circles(dots.x[pick], dots.y[pick], dots.radius[pick])
            if opacity < 1.0:
                yield "</g>\n"
        yield "</g>\n"
    # Lines after every dot group, as the line pass draws them over the surfaces.
    for ident, lines in zip(idents[len(names):], stipples.lines):
        yield (f'<g id="{ident}" fill="none" stroke="{_hex(lines.color)}" '
               f'stroke-width="{lines.width:g}" stroke-linecap="round" '
               'stroke-linejoin="round">\n')
        opacity = np.asarray(lines.opacity)
        for level in np.unique(opacity)[::-1]:
            if level < 1.0:
                yield f'<g stroke-opacity="{level:g}">\n'
            yield "".join(f'<path d="{path_data(p, c)}"/>\n' for p, c, o in
                          zip(lines.paths, lines.closed, opacity) if o == level)
            if level < 1.0:
                yield "</g>\n"
        yield "</g>\n"
    if stipples.labels:  # over everything
        yield label_group(stipples.labels, label_idents)
    yield "</svg>\n"


def fitted(box):
    """A text's length held to its box's width: a reader without the embedded font
    (cairosvg, Inkscape's import) sets it in another one, which stays inside the box."""
    return f' textLength="{box[2] - box[0]:.2f}" lengthAdjust="spacingAndGlyphs"'


def label_group(labels, idents):
    """The ``<g id="labels">``: per label a ``<g>`` of its leader ``<line>``, the anchor's
    ``<circle>`` and its ``<text>``, then the key's ``<text>`` lines; the bundled font
    embedded, so the text looks the same wherever the file is opened."""
    from .label_drawing import INK, anchor_radius, baseline, leader_width

    font = labels.font
    ink = "#" + "".join(f"{c:02x}" for c in INK)
    data = base64.b64encode(font.font_bytes()).decode("ascii")
    family = escape(font.family)
    out = [f'<g id="{idents[0]}" font-family="{family}, sans-serif" '
           f'font-size="{font.pixels}" fill="{ink}" stroke="{ink}" '
           f'stroke-width="{leader_width(font):g}" stroke-linecap="round">\n',
           f"<style>@font-face {{ font-family: {family}; "
           f"src: url(data:font/ttf;base64,{data}) format('truetype'); }}</style>\n"]
    radius = anchor_radius(font)
    for ident, label in zip(idents[1:], labels.layout.labels):
        (sx, sy), (ax, ay) = label.leader
        fade = f' opacity="{label.opacity:.3g}"' if label.opacity < 1.0 else ""
        out.append(f'<g id="{ident}" class="label"{fade}>'
                   f'<line x1="{sx:.2f}" y1="{sy:.2f}" x2="{ax:.2f}" y2="{ay:.2f}"/>'
                   f'<circle cx="{ax:.2f}" cy="{ay:.2f}" r="{radius:.2f}" stroke="none"/>'
                   f'<text x="{label.box_px[0]:.2f}" y="{baseline(label.box_px[1], font):.2f}" '
                   f'stroke="none"{fitted(label.box_px)}>{escape(label.text)}</text></g>\n')
    for line in labels.layout.key:
        out.append(f'<text class="key" x="{line.box_px[0]:.2f}" '
                   f'y="{baseline(line.box_px[1], font):.2f}" stroke="none" '
                   f'xml:space="preserve"{fitted(line.box_px)}>{escape(line.text)}</text>\n')
    out.append("</g>\n")
    return "".join(out)


def path_data(points, closed):
    """SVG path data of a polyline: "Mx yLx y x y ..." (and "Z" when it closes)."""
    xy = [f"{x:.2f} {y:.2f}" for x, y in np.asarray(points, dtype=np.float64).tolist()]
    return f"M{xy[0]}L{' '.join(xy[1:])}{'Z' if closed else ''}"


def svg_text(stipples):
    return "".join(svg_parts(stipples))


def write_svg(path, stipples):
    """Write ``stipples`` as an SVG file, atomically."""
    with atomic_output(path) as tmp, open(tmp, "w", encoding="utf-8") as f:
        for part in svg_parts(stipples):
            f.write(part)
    return path
