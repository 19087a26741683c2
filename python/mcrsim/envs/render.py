"""A fluoroscopy-like projection of an anatomy and the instrument, drawn with numpy: the vessels' lumen (from
the centerlines and their radii) as contrast-filled grey on a bright field, the instrument dark, the target red.
The projection is along the anatomy's thinnest axis (anterior-posterior for the aortic arch, the plate's normal
for the planar phantoms)."""
from __future__ import annotations

import numpy as np


class Fluoroscopy:
    def __init__(self, centerlines, target_point, size=(128, 128), margin=0.01):
        samples = np.concatenate([c for _, c in centerlines])  # rows x, y, z, radius
        lo = (samples[:, :3] - samples[:, 3:]).min(axis=0) - margin
        hi = (samples[:, :3] + samples[:, 3:]).max(axis=0) + margin
        axis = int(np.argmin(hi - lo))
        # Image axes: the other two, in order; the second is drawn upwards (z cranial for the vessels).
        self.axes = [k for k in range(3) if k != axis]
        self.height, self.width = size
        extent = (hi - lo)[self.axes]
        self.scale = min((self.width - 1) / extent[0], (self.height - 1) / extent[1])  # pixels per metre
        centre = 0.5 * (lo + hi)[self.axes]
        self.origin = centre - 0.5 * np.array([self.width - 1, self.height - 1]) / self.scale
        self.target = np.asarray(target_point, dtype=float)
        self.background = self._background(samples)

    def pixels(self, points):
        """Column and row (floating point) of world points."""
        p = (np.asarray(points, dtype=float)[..., self.axes] - self.origin) * self.scale
        return p[..., 0], (self.height - 1) - p[..., 1]

    def _background(self, samples):
        image = np.full((self.height, self.width), 230.0)
        cols, rows = self.pixels(samples[:, :3])
        radius = samples[:, 3] * self.scale
        yy, xx = np.mgrid[0:self.height, 0:self.width]
        lumen = np.zeros((self.height, self.width), dtype=bool)
        for c, r, rad in zip(cols, rows, radius):
            r0, r1 = int(max(r - rad - 1, 0)), int(min(r + rad + 2, self.height))
            c0, c1 = int(max(c - rad - 1, 0)), int(min(c + rad + 2, self.width))
            if r0 >= r1 or c0 >= c1:
                continue
            d2 = (yy[r0:r1, c0:c1] - r) ** 2 + (xx[r0:r1, c0:c1] - c) ** 2
            lumen[r0:r1, c0:c1] |= d2 <= rad * rad
        image[lumen] = 150.0
        rgb = np.repeat(image[:, :, None], 3, axis=2).astype(np.uint8)
        self._disk(rgb, self.target, 3, (200, 40, 40))
        return rgb

    def _disk(self, rgb, point, radius, colour):
        c, r = self.pixels(point)
        yy, xx = np.ogrid[0:self.height, 0:self.width]
        rgb[(yy - r) ** 2 + (xx - c) ** 2 <= radius * radius] = colour

    def draw(self, nodes):
        """The image with the instrument's nodes (m, the part inside the body) drawn as a polyline."""
        rgb = self.background.copy()
        nodes = np.asarray(nodes, dtype=float)
        if len(nodes) >= 2:
            seg = np.diff(nodes, axis=0)
            pixels_long = np.linalg.norm(seg[:, self.axes], axis=1) * self.scale
            steps = np.maximum(np.ceil(pixels_long * 2).astype(int), 1)
            pts = np.concatenate([nodes[i] + np.linspace(0, 1, s, endpoint=False)[:, None] * seg[i]
                                  for i, s in enumerate(steps)] + [nodes[-1:]])
        else:
            pts = nodes
        cols, rows = self.pixels(pts)
        cols = np.rint(cols).astype(int)
        rows = np.rint(rows).astype(int)
        for dr in (-1, 0, 1):
            for dc in (-1, 0, 1):
                r, c = rows + dr, cols + dc
                ok = (r >= 0) & (r < self.height) & (c >= 0) & (c < self.width)
                rgb[r[ok], c[ok]] = (25, 25, 25)
        return rgb
