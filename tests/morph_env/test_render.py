import numpy as np
import pytest

pytest.importorskip("matplotlib")

from morph_env import render as rd  # noqa: E402
from morph_env.render import fixed_limits, render_frame, save_gif  # noqa: E402

N = 9
L = 80.0
W_MM = 20.0
ROD_RGB = np.array([0x5B, 0x84, 0xB1])       # default band fill (render._ROD_COLOUR)


def straight(sign=1.0):
    z = np.linspace(0.0, sign * L, N)
    return np.stack([np.zeros(N), np.zeros(N), z], axis=1)[None]


def bent():
    th = np.linspace(0.0, np.pi / 2, N)
    r = L / (np.pi / 2)
    return np.stack([r * (1 - np.cos(th)), np.zeros(N), r * np.sin(th)], axis=1)[None]


def rod_pixels(img, tol=12):
    return np.all(np.abs(img.astype(int) - ROD_RGB) <= tol, axis=-1)


def test_shape_dtype_exact_size():
    for size in [(480, 480), (123, 457), (300, 900)]:
        img = render_frame(straight(), width_mm=W_MM, size=size)
        assert img.shape == (*size, 3) and img.dtype == np.uint8
    img = render_frame(straight()[0], width_mm=W_MM, size=(200, 150), views="xy")
    assert img.shape == (200, 150, 3)


def test_straight_and_bent_differ():
    lim = fixed_limits(L, width_mm=W_MM)
    a = render_frame(straight(), width_mm=W_MM, limits_mm=lim)
    b = render_frame(bent(), width_mm=W_MM, limits_mm=lim)
    assert np.count_nonzero(np.any(a != b, axis=-1)) > 500


def test_vertical_rod_drawn_in_upper_half_of_xz_view():
    H, W = 400, 400
    img = render_frame(straight(+1), width_mm=W_MM, size=(H, W), views=("xz",))
    up = rod_pixels(img)
    down = rod_pixels(render_frame(straight(-1), width_mm=W_MM, size=(H, W), views=("xz",)))
    assert up[: H // 2].sum() > 1000 and up[int(0.55 * H):].sum() == 0
    assert down[int(0.45 * H):].sum() > 1000 and down[: int(0.45 * H)].sum() == 0
    # horizontally centred on the base: x = 0 is the middle of the panel (#f7f7f7 face)
    panel = np.nonzero(np.all(img == 0xF7, axis=-1).sum(axis=0) > H // 4)[0]
    cols = np.nonzero(up.any(axis=0))[0]
    assert abs(cols.mean() - 0.5 * (panel.min() + panel.max())) < 2
    assert 0.03 * W < cols.max() - cols.min() < 0.2 * W          # about 20 / 168 of the panel


def test_two_views_side_by_side():
    # rod bent towards +x: in the xz view (left) it leans right, in the yz view (right)
    # it stays vertical; both views show it
    img = rod_pixels(render_frame(bent(), width_mm=W_MM, size=(300, 600)))
    left, right = img[:, :300], img[:, 300:]
    assert left.sum() > 500 and right.sum() > 500
    lean_left = np.nonzero(left.any(0))[0].mean()          # same panel layout in both
    lean_right = np.nonzero(right.any(0))[0].mean()
    assert lean_left > lean_right + 5


def test_colours_target_object_change_image():
    lim = fixed_limits(L, width_mm=W_MM)
    base = render_frame(straight(), width_mm=W_MM, limits_mm=lim)
    tgt = render_frame(straight(), width_mm=W_MM, limits_mm=lim, target_points=bent()[0])
    assert np.any(base != tgt)
    red = np.all(np.abs(tgt.astype(int) - [0xD6, 0x27, 0x28]) <= 20, axis=-1)
    assert red.sum() > 50
    arrow = render_frame(straight(), width_mm=W_MM, limits_mm=lim, target_points=bent()[0],
                         target_tangent=(1.0, 0.0, 0.0))
    assert np.any(arrow != tgt)
    tip = render_frame(straight(), width_mm=W_MM, limits_mm=lim, target_points=[30.0, 0, 50])
    assert np.any(tip != base)
    for obj in ({"shape": "sphere", "center_mm": (40.0, 0.0, 40.0), "radius_mm": 12.0},
                {"shape": "cylinder", "center_mm": (40.0, 0.0, 40.0), "radius_mm": 10.0,
                 "axis": (0.0, 1.0, 0.0)}):
        img = render_frame(straight(), width_mm=W_MM, limits_mm=lim, obj=obj)
        # grey #9a9a9a at alpha 0.75 over the #f7f7f7 panel: about (177, 177, 177)
        grey = np.all(np.abs(img.astype(int) - 177) <= 6, axis=-1)
        base_grey = np.all(np.abs(base.astype(int) - 177) <= 6, axis=-1)   # antialiasing
        assert grey.sum() > base_grey.sum() + 200
    z = render_frame(straight(), width_mm=W_MM, limits_mm=lim,
                     zone_values=np.linspace(0, 1, N - 1)[None],
                     temperatures_K=np.linspace(295, 360, N - 1)[None])
    assert np.any(z != base) and rod_pixels(z).sum() < rod_pixels(base).sum() / 10


def test_zone_of_node_gathers_per_zone_values():
    lim = fixed_limits(L, width_mm=W_MM)
    zon = np.repeat([0, 1], (N - 1) // 2)
    a = render_frame(straight(), width_mm=W_MM, limits_mm=lim, zone_of_node=zon,
                     zone_values=[0.1, 0.9], temperatures_K=[300.0, 350.0])
    b = render_frame(straight(), width_mm=W_MM, limits_mm=lim,
                     zone_values=np.array([0.1, 0.9])[zon],
                     temperatures_K=np.array([300.0, 350.0])[zon])
    np.testing.assert_array_equal(a, b)
    with pytest.raises(ValueError, match="zone_of_node"):
        render_frame(straight(), width_mm=W_MM, zone_of_node=zon + 5, zone_values=[0.1, 0.9])


def test_deterministic_and_history_independent():
    kw = dict(width_mm=W_MM, target_points=bent()[0], target_tangent=(1, 0, 0),
              obj={"shape": "sphere", "center_mm": (40, 0, 40), "radius_mm": 10},
              temperatures_K=np.full((1, N - 1), 320.0), title="t = 3")
    a = render_frame(bent(), **kw)
    render_frame(straight(-1), width_mm=5.0, limits_mm=(-300, 300), title="other")
    b = render_frame(bent(), **kw)
    np.testing.assert_array_equal(a, b)
    rd._cache.clear()                            # a freshly built figure: same pixels
    np.testing.assert_array_equal(a, render_frame(bent(), **kw))


def test_multiple_rods_and_end_on_view():
    # three fingers hanging from a palm, seen end-on in the xy view: squares appear
    ang = 2 * np.pi * np.arange(3) / 3
    base = 40.0 * np.stack([np.cos(ang), np.sin(ang), np.zeros(3)], 1)
    c = base[:, None, :] + np.linspace(0, -L, N)[None, :, None] * np.array([0, 0, 1.0])
    img = render_frame(c, width_mm=W_MM, views=("xz", "yz", "xy"), size=(200, 600))
    assert rod_pixels(img[:, 400:]).sum() > 100


def test_fixed_limits_and_limits_argument():
    lim = fixed_limits(80.0, width_mm=20.0, margin=0.0)
    np.testing.assert_allclose(lim, [[-90, 90]] * 3)
    a = render_frame(straight(), width_mm=W_MM, limits_mm=(-200.0, 200.0))
    b = render_frame(straight(), width_mm=W_MM, limits_mm=np.array([[-200, 200]] * 3))
    np.testing.assert_array_equal(a, b)
    assert rod_pixels(a).sum() < rod_pixels(render_frame(straight(), width_mm=W_MM)).sum()


@pytest.mark.parametrize("kwargs, name", [
    (dict(centerlines=np.zeros((1, 5, 2))), "centerlines"),
    (dict(centerlines=np.zeros((1, 1, 3))), "centerlines"),
    (dict(centerlines=np.zeros((1, 2, 5, 3))), "centerlines"),
    (dict(centerlines=np.where(np.arange(27).reshape(1, 9, 3) == 4, np.nan, 1.0)), "centerlines"),
    (dict(width_mm=0.0), "width_mm"),
    (dict(width_mm=np.nan), "width_mm"),
    (dict(zone_values=np.full((1, 8), 1.5)), "zone_values"),
    (dict(zone_values=np.zeros((1, 7))), "zone_values"),
    (dict(zone_values=np.full((1, 8), np.nan)), "zone_values"),
    (dict(temperatures_K=np.full((2, 8), 300.0)), "temperatures_K"),
    (dict(target_points=np.zeros((4, 2))), "target_points"),
    (dict(target_points=[np.nan, 0, 0]), "target_points"),
    (dict(target_points=[0, 0, 1.0], target_tangent=(0, 0, 0)), "target_tangent"),
    (dict(obj={"shape": "cube", "center_mm": (0, 0, 0), "radius_mm": 1}), "shape"),
    (dict(obj={"shape": "sphere", "center_mm": (0, 0), "radius_mm": 1}), "center_mm"),
    (dict(obj={"shape": "sphere", "center_mm": (0, 0, 0), "radius_mm": -1}), "radius_mm"),
    (dict(size=(10, 480)), "size"),
    (dict(views=("xz", "zz")), "views"),
    (dict(limits_mm=(5.0, -5.0)), "limits_mm"),
    (dict(limits_mm=(0.0, np.inf)), "limits_mm"),
])
def test_bad_input_names_parameter(kwargs, name):
    kw = dict(centerlines=straight(), width_mm=W_MM)
    kw.update(kwargs)
    c = kw.pop("centerlines")
    with pytest.raises(ValueError, match=name):
        render_frame(c, **kw)


def test_save_gif(tmp_path):
    from PIL import Image

    lim = fixed_limits(L, width_mm=W_MM)
    frames = [render_frame(x, width_mm=W_MM, limits_mm=lim, size=(120, 200))
              for x in (straight(), bent(), straight())]
    path = save_gif(frames, tmp_path / "demo.gif", fps=4)
    with Image.open(path) as im:
        assert im.size == (200, 120) and im.n_frames == 3
    with pytest.raises(ValueError, match="frames"):
        save_gif([], tmp_path / "x.gif")
    with pytest.raises(ValueError, match=r"frames\[1\]"):
        save_gif([frames[0], frames[1][:10]], tmp_path / "x.gif")
