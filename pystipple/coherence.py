"""Frame-coherence measurements: do dots stick to the surface, keep size and density?

A frame is the stippled image plus the attribute pass (object-space
position, intensity) and the camera that drew it.  Dots are 4-connected
groups of pixels at least half dark.
"""

from dataclasses import dataclass

import numpy as np

from .cube_mapping import TONE_TOLERANCE, clamp_intensity


@dataclass
class Frame:
    image: np.ndarray  # (H, W, 3|4) uint8
    attributes: dict  # from OffscreenWindow.render_attributes
    camera: object  # the Camera that drew it
    anchors: np.ndarray  # (actors, 3) anchor of each actor's positions

    @classmethod
    def capture(cls, window, renderer):
        import copy

        image = window.render(renderer)
        attributes = window.render_attributes(renderer)
        anchors = np.array([a.mapper.anchor for a in renderer.actors])
        return cls(image, attributes, copy.deepcopy(renderer.camera), anchors)

    @property
    def darkness(self):
        return darkness(self.image)

    def world(self):
        """(H, W, 3) float64 surface points; NaN where no surface covers a pixel."""
        att = self.attributes
        out = np.full(att["position"].shape, np.nan)
        m = att["mask"]
        out[m] = self.anchors[att["actor"][m]] + att["position"][m].astype(np.float64)
        return out


@dataclass
class Dots:
    centroids: np.ndarray  # (k, 2) row, column
    areas: np.ndarray  # (k,) pixels


def darkness(image):
    """0 for white paper, 1 for a black dot (from the RGB mean)."""
    return 1.0 - image[..., :3].astype(np.float64).mean(axis=-1) / 255.0


def find_dots(dark, mask=None, threshold=0.5):
    from scipy import ndimage

    black = dark >= threshold
    if mask is not None:
        black &= mask
    labels, count = ndimage.label(black)  # 4-connected: diagonal dots stay apart
    if count == 0:
        return Dots(np.zeros((0, 2)), np.zeros(0))
    index = np.arange(1, count + 1)
    centroids = np.array(ndimage.center_of_mass(black, labels, index)).reshape(-1, 2)
    areas = np.bincount(labels.ravel(), minlength=count + 1)[1:].astype(np.float64)
    return Dots(centroids, areas)


def project(camera, points, width, height):
    """Pixel (row, column) of world points, row 0 at the top; NaN behind the camera."""
    p = np.c_[points, np.ones(len(points))]
    clip = p @ (camera.projection_matrix(width / height) @ camera.view_matrix()).T
    w = clip[:, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[:, :3] / w[:, None]
    col = (ndc[:, 0] + 1.0) * width / 2.0 - 0.5
    row = (1.0 - ndc[:, 1]) * height / 2.0 - 0.5
    out = np.c_[row, col]
    out[w <= 0] = np.nan
    return out


def tone_index(intensity, tones):
    i = clamp_intensity(intensity) - TONE_TOLERANCE
    return tones - 1 - np.clip(np.floor(i * tones), 0, tones - 1).astype(int)


def dot_persistence(a, b, tones, radius=1.0):
    """Share of frame ``a``'s dots found again in ``b`` within ``radius`` pixels.

    Each dot's surface point is moved with the surface (projected with b's
    camera); dots whose point is hidden or off screen in b are left out.
    Returns counts and shares for dots whose tone is unchanged between the
    frames (these should persist) and for the rest.
    """
    from scipy.spatial import cKDTree

    h, w = a.image.shape[:2]
    dots_a = find_dots(a.darkness, a.attributes["mask"])
    dots_b = find_dots(b.darkness, b.attributes["mask"])
    result = {"dots": len(dots_a.areas), "unchanged": 0, "unchanged_found": 0,
              "changed": 0, "changed_found": 0}
    if len(dots_a.areas) == 0:
        return _shares(result)
    pix = np.rint(dots_a.centroids).astype(int)
    covered = a.attributes["mask"][pix[:, 0], pix[:, 1]]
    pix, centroids = pix[covered], dots_a.centroids[covered]
    world_a = a.world()[pix[:, 0], pix[:, 1]]
    tone_a = tone_index(a.attributes["intensity"][pix[:, 0], pix[:, 1]], tones)
    # The surface moves the dot's centre as it moves the pixel centre next to it.
    q = centroids + project(b.camera, world_a, w, h) - pix
    qi = np.rint(np.nan_to_num(q, nan=-1)).astype(int)
    inside = (qi[:, 0] >= 0) & (qi[:, 0] < h) & (qi[:, 1] >= 0) & (qi[:, 1] < w)
    qi = np.clip(qi, 0, [h - 1, w - 1])
    world_b = b.world()[qi[:, 0], qi[:, 1]]
    tolerance = np.array([3.0 * b.camera.world_per_pixel(x, h) for x in world_a])
    visible = inside & (np.linalg.norm(world_b - world_a, axis=1) < tolerance)
    tone_b = tone_index(b.attributes["intensity"][qi[:, 0], qi[:, 1]], tones)
    if len(dots_b.areas):
        nearest, _ = cKDTree(dots_b.centroids).query(np.nan_to_num(q), distance_upper_bound=radius + 1e-9)
        found = np.isfinite(nearest)
    else:
        found = np.zeros(len(q), bool)
    same = visible & (tone_a == tone_b)
    other = visible & (tone_a != tone_b)
    result.update(unchanged=int(same.sum()), unchanged_found=int((found & same).sum()),
                  changed=int(other.sum()), changed_found=int((found & other).sum()))
    return _shares(result)


def _shares(r):
    r["persistence_unchanged"] = r["unchanged_found"] / r["unchanged"] if r["unchanged"] else None
    r["persistence_changed"] = r["changed_found"] / r["changed"] if r["changed"] else None
    return r


def density_and_size(dark, mask):
    """Dots per covered pixel and mean dot area in pixels."""
    dots = find_dots(dark, mask)
    covered = int(mask.sum())
    return {"dots": len(dots.areas), "covered": covered,
            "density": len(dots.areas) / covered if covered else 0.0,
            "dot_area": float(dots.areas.mean()) if len(dots.areas) else 0.0}


def screen_space_darkness(attributes, grey, texture_screen_size):
    """The baseline that ignores the surface: the tone texture fixed in window coordinates."""
    h, w = attributes["mask"].shape
    n = grey.shape[0]
    texel = texture_screen_size / n
    rows = (np.arange(h) // texel).astype(int) % n
    cols = (np.arange(w) // texel).astype(int) % n
    g = grey[np.ix_(rows, cols)] / 255.0
    reach = clamp_intensity(attributes["intensity"]) - TONE_TOLERANCE
    dark = (g >= reach).astype(np.float64)
    return np.where(attributes["mask"], dark, 0.0)


def screen_space_frame(frame, grey, texture_screen_size):
    """A copy of ``frame`` whose image is the screen-space baseline."""
    dark = screen_space_darkness(frame.attributes, grey, texture_screen_size)
    image = np.repeat(((1.0 - dark) * 255).astype(np.uint8)[..., None], 3, axis=-1)
    return Frame(image, frame.attributes, frame.camera, frame.anchors)
