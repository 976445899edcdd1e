"""Fast orthographic frames of the rod centrelines, for the envs' ``render()``.

``render_frame`` draws R rods (fingers) as bands of the structure's width in one to
three orthographic views side by side and returns an (H, W, 3) uint8 RGB array:

* band fill   = ``zone_values`` in [0, 1] per segment (e.g. normalised bath pH), viridis;
* band outline = ``temperatures_K`` per segment, blue (295 K, glassy / locked) to red
  (360 K, rubbery);
* target centreline / tip point(s) as a dashed red line with a marker, and the target
  tip tangent as an arrow at the last target point;
* a rigid object (sphere or cylinder) as a grey silhouette;
* each rod's clamped base as a short dark bar.

Matplotlib (the ``plot`` extra) is imported lazily, on the first frame. The figure,
canvas, axes and colourbars are built once per (size, views, colourbars shown) and
re-used (a small LRU cache). The static part (axes, ticks, labels, colourbars) is drawn
once per set of limits and saved; a frame restores it and draws only its own artists
onto the Agg buffer (blitting): about 5-18 ms per 480 x 480 frame on the 2-core dev
machine, ~90 ms when the limits change. Default limits are rounded up to 1-1.25-1.5-2-
2.5-3-4-5-6-8 steps so they rarely change. Nothing touches pyplot's global state except
``show_frame`` (the ``"human"`` render mode), which opens one interactive window if a
GUI backend exists. Not re-entrant across threads beyond a module lock.

Views: ``"xz"`` has x to the right and z up (seen along +y), ``"yz"`` has y to the
right and z up (seen along -x), ``"xy"`` has x to the right and y up (seen along -z).
Rods are drawn far-to-near in each view. Every view uses the same equal-aspect limits;
pass ``limits_mm`` (e.g. from ``fixed_limits`` at reset) so frames of one episode do
not jump.
"""
from __future__ import annotations

import threading
from collections import OrderedDict

import numpy as np

from solver._validate import check_scalar

__all__ = ["render_frame", "fixed_limits", "save_gif", "show_frame", "T_GLASSY_K",
           "T_RUBBERY_K", "VIEWS"]

T_GLASSY_K = 295.0       # blue end of the outline colour scale
T_RUBBERY_K = 360.0      # red end
VIEWS = {                # view -> (horizontal axis, vertical axis, toward-viewer axis, sign)
    "xz": (0, 2, 1, -1.0),
    "yz": (1, 2, 0, +1.0),
    "xy": (0, 1, 2, +1.0),
}
_AXIS_NAMES = "xyz"
_DPI = 100.0
_ROD_COLOUR = "#5b84b1"        # band fill without zone values
_OUTLINE_COLOUR = "#2b2b2b"    # band outline without temperatures
_TARGET_COLOUR = "#d62728"
_OBJECT_COLOUR = "#9a9a9a"
_CACHE_MAX = 6

_cache: OrderedDict = OrderedDict()
_lock = threading.Lock()


# ---------------------------------------------------------------------------- checks
def _finite_array(name, value, dtype=float):
    try:
        arr = np.asarray(value, dtype=dtype)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array, got {type(value).__name__}") from None
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains non-finite values (NaN or inf)")
    return arr


def _check_centerlines(centerlines):
    c = _finite_array("centerlines", centerlines)
    if c.ndim == 2:
        c = c[None]
    if c.ndim != 3 or c.shape[2] != 3 or c.shape[1] < 2 or c.shape[0] < 1:
        raise ValueError(f"centerlines must have shape (R, n, 3) with R >= 1 and n >= 2 "
                         f"(or (n, 3) for one rod), got shape {np.shape(centerlines)}")
    return c


def _segment_field(name, value, zone_of_node, R, n):
    """Per-segment (R, n-1) values from per-segment arrays or per-zone arrays gathered
    through ``zone_of_node``. Segments of zone -1 get NaN (drawn with the default)."""
    if value is None:
        return None
    v = _finite_array(name, value)
    if zone_of_node is not None and v.ndim == 1:
        zi = zone_of_node
        out = np.full((R, n - 1), np.nan)
        ok = zi >= 0
        if np.any(zi[ok] >= v.size):
            raise ValueError(f"zone_of_node refers to zone {int(zi.max())} but {name} has only "
                             f"{v.size} zone values")
        out[ok] = v[zi[ok]]
        return out
    try:
        return np.broadcast_to(v, (R, n - 1)).astype(float)
    except ValueError:
        raise ValueError(f"{name} must have shape (R, n-1) = ({R}, {n - 1}) or (n-1,) (one "
                         f"value per segment), or (n_zones,) together with zone_of_node; got "
                         f"shape {v.shape}") from None


def _check_zone_of_node(zone_of_node, R, n):
    if zone_of_node is None:
        return None
    z = np.asarray(zone_of_node)
    if z.dtype.kind not in "iu":
        if z.dtype.kind == "f" and np.all(np.isfinite(z)) and np.all(z == np.round(z)):
            z = z.astype(np.int64)
        else:
            raise ValueError(f"zone_of_node must hold integer zone indices, got dtype {z.dtype}")
    try:
        z = np.broadcast_to(z, (R, n - 1)).astype(np.int64)
    except ValueError:
        raise ValueError(f"zone_of_node must have shape (R, n-1) = ({R}, {n - 1}) or "
                         f"(n-1,) (zone index of each segment), got shape {z.shape}") from None
    if np.any(z < -1):
        raise ValueError("zone_of_node entries must be >= -1 (-1: segment in no zone)")
    return z


def _check_obj(obj):
    if obj is None:
        return None
    get = (obj.get if isinstance(obj, dict) else lambda k, d=None: getattr(obj, k, d))
    shape = get("shape")
    if shape not in ("sphere", "cylinder"):
        raise ValueError(f"obj['shape'] must be 'sphere' or 'cylinder', got {shape!r}")
    center = _finite_array("obj['center_mm']", get("center_mm"))
    if center.shape != (3,):
        raise ValueError(f"obj['center_mm'] must have shape (3,), got {center.shape}")
    radius = check_scalar("obj['radius_mm']", get("radius_mm"), 0.0, lo_open=True)
    axis = _finite_array("obj['axis']", get("axis", (0.0, 1.0, 0.0)))
    if axis.shape != (3,) or np.linalg.norm(axis) == 0.0:
        raise ValueError(f"obj['axis'] must be a non-zero (3,) vector, got {axis!r}")
    length = get("length_mm")
    if length is not None:
        length = check_scalar("obj['length_mm']", length, 0.0, lo_open=True)
    return dict(shape=shape, center=center, radius=radius,
                axis=axis / np.linalg.norm(axis), length=length)


def _check_size(size):
    try:
        H, W = (int(s) for s in size)
        ok = all(int(s) == s for s in size) and len(tuple(size)) == 2
    except (TypeError, ValueError):
        ok = False
    if not ok or not (32 <= H <= 4096 and 32 <= W <= 4096):
        raise ValueError(f"size must be (H, W) integers in [32, 4096], got {size!r}")
    return H, W


def _check_views(views):
    if isinstance(views, str):
        views = (views,)
    views = tuple(views)
    if not 1 <= len(views) <= 3 or any(v not in VIEWS for v in views) \
            or len(set(views)) != len(views):
        raise ValueError(f"views must be 1-3 distinct names from {tuple(VIEWS)}, got {views!r}")
    return views


def _check_limits(limits_mm):
    lim = _finite_array("limits_mm", limits_mm)
    if lim.shape == (2,):
        lim = np.tile(lim, (3, 1))
    if lim.shape != (3, 2) or np.any(lim[:, 1] <= lim[:, 0]):
        raise ValueError(f"limits_mm must be (lo, hi) or ((xlo, xhi), (ylo, yhi), (zlo, zhi)) "
                         f"with lo < hi, got {np.asarray(limits_mm).tolist()}")
    return lim


def fixed_limits(length_mm, *, base_mm=(0.0, 0.0, 0.0), width_mm=0.0, margin=0.1):
    """(3, 2) limits for a whole episode: ``base_mm`` +- (length + width/2)(1 + margin).

    ``length_mm`` is the reach to cover from the base (the rod length, or for a gripper
    the base radius plus the finger length)."""
    L = check_scalar("length_mm", length_mm, 0.0, lo_open=True)
    w = check_scalar("width_mm", width_mm, 0.0)
    m = check_scalar("margin", margin, 0.0, 10.0)
    b = _finite_array("base_mm", base_mm)
    if b.shape != (3,):
        raise ValueError(f"base_mm must have shape (3,), got {b.shape}")
    e = (L + 0.5 * w) * (1.0 + m)
    return np.stack([b - e, b + e], axis=1)


def _default_limits(c, width, targets, obj):
    base = c[:, 0].mean(axis=0)
    pts = [c.reshape(-1, 3)]
    if targets is not None:
        pts.append(targets)
    ext = np.abs(np.concatenate(pts) - base).max() + 0.5 * width
    if obj is not None:
        ext = max(ext, np.abs(obj["center"] - base).max() + obj["radius"])
    return np.stack([base - _nice(1.05 * ext), base + _nice(1.05 * ext)], axis=1)


def _nice(x):
    """Smallest of 1, 1.25, 1.5, 2, 2.5, 3, 4, 5, 6, 8 (x 10^k) >= x: default limits
    change in steps, so they rarely jump (and the cached background is re-used)."""
    x = max(float(x), 1e-3)
    e = 10.0 ** np.floor(np.log10(x))
    for m in (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0):
        if m * e >= x * (1 - 1e-12):
            return m * e
    return 10.0 * e


# ---------------------------------------------------------------------------- figure
class _Frame:
    """One cached Figure + Agg canvas with fixed, hand-placed square axes."""

    def __init__(self, H, W, views, zone_bar, temp_bar):
        from matplotlib import colormaps
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize
        from matplotlib.figure import Figure
        from matplotlib.ticker import MaxNLocator

        self.H, self.W, self.views = H, W, views
        # + 0.25 px so that int(inches * dpi) cannot round down below the wanted size
        self.fig = Figure(figsize=((W + 0.25) / _DPI, (H + 0.25) / _DPI), dpi=_DPI)
        self.fig.patch.set_facecolor("white")
        self.canvas = FigureCanvasAgg(self.fig)
        self.fs = float(np.clip(8.0 * min(H, W / len(views)) / 300.0, 5.5, 12.0))
        self.cmap_zone = colormaps["viridis"]
        self.cmap_T = colormaps["coolwarm"]
        self.norm_T = Normalize(T_GLASSY_K, T_RUBBERY_K)

        n_bars = int(zone_bar) + int(temp_bar)
        px = self.fs / 72 * _DPI                          # one font size in pixels
        title_h, bar_row = 2.0 * px, 3.4 * px
        bar_h = n_bars * bar_row
        pad_l, pad_b, pad_r = 5.2 * px, 3.4 * px, 0.8 * self.fs
        cell_w = W / len(views)
        side = max(8.0, min(cell_w - pad_l - pad_r, H - title_h - bar_h - pad_b - 0.3 * px))
        y0 = bar_h + pad_b + 0.5 * (H - title_h - bar_h - pad_b - side)   # panel bottom
        bars_top = y0 - pad_b
        self.axes, self.side_px = [], side
        for k, v in enumerate(views):
            x0 = k * cell_w + pad_l + 0.5 * (cell_w - pad_l - pad_r - side)
            ax = self.fig.add_axes((x0 / W, y0 / H, side / W, side / H))
            h, vv = VIEWS[v][:2]
            ax.set_xlabel(f"{_AXIS_NAMES[h]} [mm]", fontsize=self.fs, labelpad=1)
            ax.set_ylabel(f"{_AXIS_NAMES[vv]} [mm]", fontsize=self.fs, labelpad=1)
            ax.tick_params(labelsize=0.85 * self.fs, length=2, pad=1)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.yaxis.set_major_locator(MaxNLocator(5))
            ax.set_facecolor("#f7f7f7")
            ax.set_autoscale_on(False)
            ax.text(0.02, 0.98, v, transform=ax.transAxes, ha="left", va="top",
                    fontsize=self.fs, color="#555555")
            self.axes.append(ax)
        self.title = self.fig.text(0.5, min(y0 + side + 0.5 * title_h, H - 0.6 * title_h) / H,
                                   "", ha="center", va="center", fontsize=1.1 * self.fs)
        bar_w = min(0.6 * W, 360.0)
        row = 0
        for show, cmap, norm, label in (
                (zone_bar, self.cmap_zone, Normalize(0.0, 1.0), "fill: zone value (norm. pH)"),
                (temp_bar, self.cmap_T, self.norm_T,
                 "outline: T [K]  (blue glassy / locked, red rubbery)")):
            if not show:
                continue
            yb = bars_top - (row + 1) * bar_row + 1.9 * px
            cax = self.fig.add_axes(((W - bar_w) / 2 / W, yb / H, bar_w / W, 0.9 * px / H))
            cb = self.fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), cax=cax,
                                   orientation="horizontal")
            cb.ax.tick_params(labelsize=0.8 * self.fs, length=2, pad=1)
            cb.ax.set_title(label, fontsize=0.85 * self.fs, pad=1.5)
            cb.locator = MaxNLocator(6)
            cb.update_ticks()
            row += 1
        self.dynamic: list = []
        self._bg = None           # (limits key, saved background of the static figure)

    def clear(self):
        for a in self.dynamic:
            a.remove()
        self.dynamic = []

    def add(self, artist):
        self.dynamic.append(artist)
        return artist

    def set_limits(self, lims2d):
        """lims2d: per axes (xlo, xhi, ylo, yhi). Re-draws the static background (axes,
        ticks, labels, colourbars) only when the limits change."""
        key = tuple(tuple(float(x) for x in l) for l in lims2d)
        if self._bg is not None and self._bg[0] == key:
            return
        for ax, (a, b, c, d) in zip(self.axes, lims2d):
            ax.set_xlim(a, b)
            ax.set_ylim(c, d)
        self.title.set_visible(False)
        self.canvas.draw()
        self.title.set_visible(True)
        self._bg = (key, self.canvas.copy_from_bbox(self.fig.bbox))

    def to_array(self):
        """Background + this frame's artists (in z-order) -> (H, W, 3) uint8."""
        self.canvas.restore_region(self._bg[1])
        renderer = self.canvas.get_renderer()
        for a in sorted(self.dynamic, key=lambda a: a.get_zorder()):
            a.draw(renderer)
        self.title.draw(renderer)
        buf = np.asarray(self.canvas.buffer_rgba())
        out = np.full((self.H, self.W, 3), 255, dtype=np.uint8)
        h, w = min(self.H, buf.shape[0]), min(self.W, buf.shape[1])
        out[:h, :w] = buf[:h, :w, :3]
        return out


def _get_frame(H, W, views, zone_bar, temp_bar) -> _Frame:
    key = (H, W, views, zone_bar, temp_bar)
    fr = _cache.get(key)
    if fr is None:
        fr = _Frame(H, W, views, zone_bar, temp_bar)
        _cache[key] = fr
        while len(_cache) > _CACHE_MAX:
            _cache.popitem(last=False)
    else:
        _cache.move_to_end(key)
    return fr


# ---------------------------------------------------------------------------- drawing
def _convex_hull(p):
    """Monotone chain hull of (k, 2) points, counter-clockwise."""
    p = p[np.lexsort((p[:, 1], p[:, 0]))]

    def half(pts):
        out = []
        for q in pts:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0:
                out.pop()
            out.append(q)
        return out

    lower, upper = half(p), half(p[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _object_outline(obj, h, v, span):
    """Projected silhouette of the object in the (h, v) plane, (k, 2) polygon or a
    circle ('circle', centre, radius)."""
    c, r = obj["center"], obj["radius"]
    if obj["shape"] == "sphere":
        return ("circle", (c[h], c[v]), r)
    a = obj["axis"]
    half = 0.5 * obj["length"] if obj["length"] is not None else 2.0 * span
    e1 = np.cross(a, [1.0, 0.0, 0.0] if abs(a[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(a, e1)
    t = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
    ring = r * (np.cos(t)[:, None] * e1 + np.sin(t)[:, None] * e2)
    pts = np.concatenate([c + half * a + ring, c - half * a + ring])[:, [h, v]]
    return ("poly", _convex_hull(pts), None)


def render_frame(centerlines, *, width_mm, zone_values=None, zone_of_node=None,
                 temperatures_K=None, target_points=None, target_tangent=None, obj=None,
                 title="", size=(480, 480), views=("xz", "yz"), limits_mm=None) -> np.ndarray:
    """Draw the rods and return an (H, W, 3) uint8 RGB frame, ``(H, W) = size``.

    centerlines    (R, n, 3) mm, scene frame (or (n, 3) for one rod); point 0 is the
                   clamped base.
    width_mm       band width of every rod in the view.
    zone_values    per-segment fill values in [0, 1]: (R, n-1), or (n-1,) for every rod;
                   with ``zone_of_node`` a 1-D array is one value per zone (n_zones,).
    zone_of_node   optional int (R, n-1) or (n-1,): zone index of each segment (-1: none),
                   used to gather per-zone ``zone_values`` / ``temperatures_K``.
    temperatures_K per-segment outline temperature like ``zone_values``; colours clip
                   to [295, 360] K.
    target_points  (m, 3) or (3,) target centreline or tip point(s).
    target_tangent (3,) target tip direction, drawn as an arrow at the last target point.
    obj            {"shape": "sphere"|"cylinder", "center_mm", "radius_mm", "axis",
                   optional "length_mm"} (or a ``RigidObject``); a cylinder without a
                   length spans the view.
    views          1-3 of "xz", "yz", "xy", side by side.
    limits_mm      (lo, hi) for every axis or a (3, 2) per-axis array; each view is made
                   equal-aspect by widening the narrower range about its centre. Default:
                   symmetric about the mean base point from the largest extent of the
                   centrelines, target and object.
    """
    c = _check_centerlines(centerlines)
    R, n = c.shape[:2]
    width = check_scalar("width_mm", width_mm, 0.0, lo_open=True)
    zon = _check_zone_of_node(zone_of_node, R, n)
    zv = _segment_field("zone_values", zone_values, zon, R, n)
    if zv is not None:
        fin = zv[np.isfinite(zv)]
        if np.any((fin < -1e-9) | (fin > 1 + 1e-9)):
            raise ValueError(f"zone_values must lie in [0, 1], got range "
                             f"[{fin.min():.4g}, {fin.max():.4g}]")
    tk = _segment_field("temperatures_K", temperatures_K, zon, R, n)
    if tk is not None and np.any(tk[np.isfinite(tk)] <= 0):
        raise ValueError("temperatures_K must be positive (kelvin)")
    tp = None
    if target_points is not None:
        tp = _finite_array("target_points", target_points)
        if tp.ndim == 1:
            tp = tp[None]
        if tp.ndim != 2 or tp.shape[1] != 3 or tp.shape[0] < 1:
            raise ValueError(f"target_points must have shape (m, 3) or (3,), got "
                             f"{np.shape(target_points)}")
    tt = None
    if target_tangent is not None:
        if tp is None:
            raise ValueError("target_tangent needs target_points (it is drawn at the last one)")
        tt = _finite_array("target_tangent", target_tangent)
        if tt.shape != (3,) or np.linalg.norm(tt) == 0.0:
            raise ValueError(f"target_tangent must be a non-zero (3,) vector, got "
                             f"{np.asarray(target_tangent).tolist()}")
        tt = tt / np.linalg.norm(tt)
    ob = _check_obj(obj)
    H, W = _check_size(size)
    views = _check_views(views)
    lim = _check_limits(limits_mm) if limits_mm is not None else _default_limits(c, width, tp, ob)

    with _lock:
        fr = _get_frame(H, W, views, zv is not None, tk is not None)
        fr.clear()
        try:
            _draw(fr, c, width, zv, tk, tp, tt, ob, lim, str(title))
            return fr.to_array()
        finally:
            fr.clear()


def _band(q, width):
    """Mitred band of ``width`` around the 2D polyline q (n, 2): left and right edge
    points (n, 2) each, or None if the polyline has no length in this view."""
    d = np.diff(q, axis=0)
    ln = np.linalg.norm(d, axis=1)
    ok = ln > 1e-9 * (np.abs(q).max() + width)
    if not np.any(ok):
        return None
    idx = np.where(ok, np.arange(len(d)), -1)
    idx = np.maximum.accumulate(idx)                    # forward fill
    first = int(np.argmax(ok))
    idx[idx < 0] = first                                # leading gaps: first valid
    u = d[idx] / ln[idx, None]
    m = np.stack([-u[:, 1], u[:, 0]], axis=1)           # segment normals
    nn = np.empty_like(q)
    nn[0], nn[-1] = m[0], m[-1]
    s = m[:-1] + m[1:]
    sl = np.linalg.norm(s, axis=1)
    flip = sl < 1e-6                                    # 180 degree reversal
    s[flip], sl[flip] = m[1:][flip], 1.0
    s /= sl[:, None]
    cos = np.maximum(np.sum(s * m[1:], axis=1), 0.5)    # mitre, limited to 2x
    nn[1:-1] = s / cos[:, None]
    off = 0.5 * width * nn
    return q + off, q - off


def _draw(fr, c, width, zv, tk, tp, tt, ob, lim, title):
    from matplotlib.collections import LineCollection, PolyCollection
    from matplotlib.patches import Circle, FancyArrowPatch, Polygon

    R, n = c.shape[:2]
    fill = np.empty((R, n - 1, 4))
    fill[:] = _rgba(_ROD_COLOUR)
    if zv is not None:
        ok = np.isfinite(zv)
        fill[ok] = fr.cmap_zone(np.clip(zv[ok], 0.0, 1.0))
    edge = np.empty((R, n - 1, 4))
    edge[:] = _rgba(_OUTLINE_COLOUR)
    if tk is not None:
        ok = np.isfinite(tk)
        edge[ok] = fr.cmap_T(fr.norm_T(np.clip(tk[ok], T_GLASSY_K, T_RUBBERY_K)))
    fr.title.set_text(title)

    lims2d = []
    for view in fr.views:
        h, v = VIEWS[view][:2]
        # equal aspect: both ranges get the larger span, about their own centres
        ch, cv = lim[h].mean(), lim[v].mean()
        half = 0.5 * max(lim[h, 1] - lim[h, 0], lim[v, 1] - lim[v, 0])
        lims2d.append((ch - half, ch + half, cv - half, cv + half))
    fr.set_limits(lims2d)

    for ax, view, (x0, x1, _, _) in zip(fr.axes, fr.views, lims2d):
        h, v, d, sgn = VIEWS[view]
        span = x1 - x0
        pt_per_mm = fr.side_px / span * 72.0 / _DPI
        lw_out = float(np.clip(0.1 * width * pt_per_mm, 1.2, 4.0))

        if ob is not None:
            kind, geo, rad = _object_outline(ob, h, v, span)
            patch = (Circle(geo, rad) if kind == "circle" else Polygon(geo, closed=True))
            patch.set(facecolor=_OBJECT_COLOUR, edgecolor="#6e6e6e", alpha=0.75, zorder=1,
                      linewidth=0.8)
            fr.add(ax.add_patch(patch))

        order = np.argsort(sgn * c[:, :, d].mean(axis=1), kind="stable")   # far first
        bars = []
        for k, r in enumerate(order):
            q = c[r][:, [h, v]]
            band = _band(q, width)
            z = 2.0 + 0.01 * k
            if band is None:             # seen end-on: the square cross-section
                ctr, hw = q.mean(axis=0), 0.5 * width
                left = np.array([ctr + (-hw, hw), ctr + (hw, hw)])
                right = np.array([ctr + (-hw, -hw), ctr + (hw, -hw)])
                fc, ec = fill[r][-1:], edge[r][-1:]
                left_end = None
            else:
                left, right = band
                fc, ec = fill[r], edge[r]
                left_end = left[0]
            quads = np.stack([left[:-1], left[1:], right[1:], right[:-1]], axis=1)
            fr.add(ax.add_collection(PolyCollection(quads, facecolors=fc, edgecolors=fc,
                                                    linewidths=0.6, zorder=z)))
            sides = np.concatenate([np.stack([left[:-1], left[1:]], 1),
                                    np.stack([right[:-1], right[1:]], 1),
                                    [[left[-1], right[-1]]]])
            fr.add(ax.add_collection(LineCollection(
                sides, colors=np.concatenate([ec, ec, ec[-1:]]), linewidths=lw_out,
                capstyle="projecting", zorder=z + 0.005)))
            if left_end is not None:   # clamp: a dark bar across the base end, 1.5 widths
                mid, half_bar = 0.5 * (left[0] + right[0]), 0.75 * (left[0] - right[0])
                bars.append([mid - half_bar, mid + half_bar])
        if bars:
            fr.add(ax.add_collection(LineCollection(bars, colors="#111111",
                                                    linewidths=max(2.0, 1.5 * lw_out),
                                                    zorder=3)))

        if tp is not None:
            p = tp[:, [h, v]]
            if len(p) > 1:
                fr.add(ax.plot(p[:, 0], p[:, 1], linestyle=(0, (4, 3)), color=_TARGET_COLOUR,
                               linewidth=1.6, zorder=4)[0])
            fr.add(ax.plot(p[-1:, 0], p[-1:, 1], marker="o", markersize=0.9 * fr.fs,
                           markerfacecolor="none", markeredgecolor=_TARGET_COLOUR,
                           markeredgewidth=1.6, linestyle="none", zorder=4.1)[0])
            fr.add(ax.plot(p[-1:, 0], p[-1:, 1], marker="+", markersize=0.9 * fr.fs,
                           color=_TARGET_COLOUR, markeredgewidth=1.2, linestyle="none",
                           zorder=4.1)[0])
            if tt is not None:
                dv = tt[[h, v]]
                if np.linalg.norm(dv) > 0.05:
                    arr = FancyArrowPatch(tuple(p[-1]), tuple(p[-1] + 0.18 * span * dv),
                                          arrowstyle="-|>", mutation_scale=1.6 * fr.fs,
                                          color=_TARGET_COLOUR, linewidth=1.6, zorder=4.2)
                    fr.add(ax.add_patch(arr))
                else:      # tangent (nearly) along the line of sight: dot in the circle
                    fr.add(ax.plot(p[-1:, 0], p[-1:, 1], marker="o",
                                   markersize=0.35 * fr.fs, color=_TARGET_COLOUR,
                                   linestyle="none", zorder=4.2)[0])


def _rgba(colour):
    from matplotlib.colors import to_rgba
    return np.array(to_rgba(colour))


# ---------------------------------------------------------------------------- output
def save_gif(frames, path, fps=5):
    """Write (H, W, 3) uint8 frames to an animated GIF (looping) with Pillow."""
    from PIL import Image

    fps = check_scalar("fps", fps, 0.0, 100.0, lo_open=True)
    frames = list(frames)
    if not frames:
        raise ValueError("frames is empty")
    arrs = [np.asarray(f) for f in frames]
    s0 = arrs[0].shape
    for i, a in enumerate(arrs):
        if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] != 3 or a.shape != s0:
            raise ValueError(f"frames[{i}] must be a uint8 (H, W, 3) array of shape {s0}, "
                             f"got {a.dtype} {a.shape}")
    imgs = [Image.fromarray(a) for a in arrs]
    imgs[0].save(str(path), save_all=True, append_images=imgs[1:],
                 duration=max(int(round(1000.0 / fps)), 20), loop=0)
    return path


_viewer = {}


def show_frame(frame, *, title="morph-env"):
    """Show a frame in one re-used interactive matplotlib window (the "human" mode).

    Returns False without drawing anything if only a non-interactive backend exists."""
    frame = np.asarray(frame)
    import matplotlib
    from matplotlib import pyplot as plt

    if matplotlib.get_backend().lower() in ("agg", "pdf", "ps", "svg", "cairo", "template"):
        return False
    if "im" not in _viewer or not plt.fignum_exists(_viewer["fig"].number):
        fig, ax = plt.subplots(num=title)
        ax.set_axis_off()
        _viewer.update(fig=fig, im=ax.imshow(frame))
        fig.tight_layout(pad=0)
        plt.show(block=False)
    else:
        _viewer["im"].set_data(frame)
    _viewer["fig"].canvas.draw_idle()
    plt.pause(0.001)
    return True
