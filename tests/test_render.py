"""Rendering: the projection by hand, ``r3kin render`` images/GIFs, and the HTML view."""

from __future__ import annotations

import csv
import json
import math
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

import r3kin
from r3kin.catalog import robots
from r3kin.cli import main
from r3kin.render.projection import (
    Camera,
    OrthoView,
    PerspectiveView,
    fit_camera,
    fit_ortho,
    look_at,
    plan,
    side,
)

CHROMIUM = "/usr/bin/chromium"


# -- projection ---------------------------------------------------------------------------
@pytest.mark.parametrize("az, el", [(0.0, 0.0), (30.0, 40.0), (-135.0, -20.0), (10.0, 90.0)])
def test_points_on_the_optical_axis_land_at_the_image_centre(az: float, el: float) -> None:
    target = np.array([0.3, -0.2, 0.5])
    view = PerspectiveView(Camera.orbit(target, az, el, 2.0, fov=40.0), 640, 480)
    eye = np.array(view.camera.eye)
    on_axis = eye + np.array([[0.1], [1.0], [3.7]]) * (target - eye)
    uv, depth, visible = view.project(on_axis)
    assert visible.all()
    np.testing.assert_allclose(uv, [[320.0, 240.0]] * 3, atol=1e-9)
    np.testing.assert_allclose(depth, [0.2, 2.0, 7.4], rtol=1e-12)


def test_a_known_point_lands_at_its_hand_computed_pixel() -> None:
    # Eye on +x at 5 m looking at the origin, z up: image right = +y, image up = +z.
    # fov 90 deg on a 480 px high image: f = 240 / tan(45 deg) = 240 px.
    view = PerspectiveView(Camera.orbit((0, 0, 0), 0.0, 0.0, 5.0, fov=90.0), 640, 480)
    assert view.focal == pytest.approx(240.0)
    np.testing.assert_allclose(view.camera.eye, [5.0, 0.0, 0.0], atol=1e-15)
    uv, depth, _ = view.project([[0.0, 1.0, 0.5], [-5.0, 1.0, 0.5]])
    # depth 5: u = 320 + 240 * 1 / 5 = 368, v = 240 - 240 * 0.5 / 5 = 216
    # depth 10 (farther): u = 320 + 24 = 344, v = 240 - 12 = 228 -- perspective shrinks
    np.testing.assert_allclose(uv, [[368.0, 216.0], [344.0, 228.0]], atol=1e-9)
    np.testing.assert_allclose(depth, [5.0, 10.0])


def test_look_at_is_a_rigid_transform_with_the_eye_at_the_origin() -> None:
    m = look_at([1.0, 2.0, 3.0], [0.0, 0.5, 0.2])
    r = m[:3, :3]
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    np.testing.assert_allclose(r @ [1.0, 2.0, 3.0] + m[:3, 3], 0.0, atol=1e-12)
    # straight down: no NaN, a valid rotation
    down = look_at([0, 0, 5.0], [0, 0, 0])
    assert np.all(np.isfinite(down))
    np.testing.assert_allclose(down[:3, :3] @ down[:3, :3].T, np.eye(3), atol=1e-12)


def test_points_behind_the_camera_are_culled() -> None:
    view = PerspectiveView(Camera.orbit((0, 0, 0), 0.0, 0.0, 5.0), 200, 100)
    pts = np.array([[0.0, 0.0, 0.0], [6.0, 0.0, 0.0], [5.0, 1.0, 0.0], [9.0, 0.3, 0.2]])
    uv, depth, visible = view.project(pts)
    assert visible.tolist() == [True, False, False, False]
    assert np.isfinite(uv[0]).all() and np.isnan(uv[1:]).all()
    np.testing.assert_allclose(depth, [5.0, -1.0, 0.0, -4.0])
    # a segment through the camera plane keeps only its part in front
    a, b, keep = view.clip_segments(np.array([[0.0, 0, 0], [6.0, 0, 0]]),
                                    np.array([[9.0, 0, 0], [7.0, 0, 0]]))
    assert keep.tolist() == [True, False]
    assert 0.0 < 5.0 - b[0, 0] < 1e-2 and a[0, 0] == 0.0


def test_plan_view_equals_dropping_z_and_side_view_dropping_y() -> None:
    rng = np.random.default_rng(7)
    p = rng.normal(size=(20, 3))
    np.testing.assert_array_equal(plan(p), p[:, :2])
    np.testing.assert_array_equal(side(p), p[:, [0, 2]])
    view = OrthoView("plan", (0.0, 0.0), 100.0, 400, 300)
    lifted = p + np.array([0.0, 0.0, 3.0])
    uv, _, visible = view.project(p)
    assert visible.all()
    np.testing.assert_array_equal(uv, view.project(lifted)[0])  # z plays no part
    np.testing.assert_allclose(uv, np.c_[200 + 100 * p[:, 0], 150 - 100 * p[:, 1]])


def test_fitted_views_keep_every_point_inside_the_image() -> None:
    robot = r3kin.load("brodtmann-fig2")
    pts = robot.points(robot.to_si([20, 30, 60, 0, 45, 0, 30, 0]))
    for view in (fit_camera(pts, 300, 200, azimuth=-35, elevation=18),
                 fit_ortho(pts, "plan", 300, 200), fit_ortho(pts, "side", 300, 200)):
        uv, _, vis = view.project(pts)
        assert vis.all()
        assert (uv[:, 0] >= 0).all() and (uv[:, 0] <= 300).all()
        assert (uv[:, 1] >= 0).all() and (uv[:, 1] <= 200).all()


def test_projection_and_core_do_not_import_matplotlib() -> None:
    code = ("import sys, r3kin, r3kin.render.projection, r3kin.render.html; "
            "r3kin.load('brodtmann-fig2').fk([0] * 8); "
            "print('matplotlib' in sys.modules or 'PIL' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


def test_missing_matplotlib_gives_the_install_hint(monkeypatch: pytest.MonkeyPatch) -> None:
    from r3kin.errors import MissingDependency
    from r3kin.render import draw

    monkeypatch.setitem(sys.modules, "matplotlib", None)
    with pytest.raises(MissingDependency, match=r"pip install 'r3kin\[plot\]'"):
        draw._matplotlib()


# -- r3kin render -------------------------------------------------------------------------
def _mid_q(robot: r3kin.Robot) -> list[float]:
    """A bent configuration inside the limits (declared units)."""
    out = []
    for i, j in enumerate(robot.table.joints):
        lo, hi = j.limits if j.limits is not None else (-90.0, 90.0)
        out.append(lo + (hi - lo) * (0.35 + 0.05 * (i % 3)))
    return out


@pytest.mark.parametrize("name", robots())
def test_render_png_of_every_robot_has_the_requested_size(name: str, tmp_path: Path) -> None:
    from PIL import Image

    robot = r3kin.load(name)
    out = tmp_path / f"{name}.png"
    q = [f"{v:.6g}" for v in _mid_q(robot)]
    assert main(["render", name, "--q", *q, "--labels", "--size", "161x123", "-o",
                 str(out)]) == 0
    with Image.open(out) as im:
        assert im.size == (161, 123)
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
        assert colours is not None and len(colours) > 20  # something was drawn


def test_render_svg_parses_and_views_plan_side(tmp_path: Path) -> None:
    from PIL import Image

    svg = tmp_path / "a.svg"
    assert main(["render", "brodtmann-fig2", "--q", "0", "30", "60", "0", "0", "0", "0", "0",
                 "--q", "0", "-30", "-60", "0", "0", "0", "0", "0", "--labels",
                 "--size", "240x180", "-o", str(svg)]) == 0
    root = ET.parse(svg).getroot()
    assert root.tag.endswith("svg")
    # matplotlib writes points: 240 x 180 px at 100 dpi = 172.8 x 129.6 pt
    assert root.get("width") == "172.8pt" and root.get("height") == "129.6pt"
    for flag in ("--plan", "--side"):
        png = tmp_path / f"v{flag}.png"
        assert main(["render", "brodtmann-fig3-scara", flag, "--size", "200x150",
                     "-o", str(png)]) == 0
        assert Image.open(png).size == (200, 150)


def test_render_draws_the_tcp_where_the_projection_puts_it(tmp_path: Path) -> None:
    from PIL import Image

    from r3kin.render.draw import make_view, scene_points

    robot = r3kin.load("brodtmann-fig2")
    q = robot.to_si([0, 30, 60, 0, 45, 0, 30, 0])
    out = tmp_path / "t.png"
    assert main(["render", "brodtmann-fig2", "--q", "0", "30", "60", "0", "45", "0", "30", "0",
                 "--view=-35,18", "--size", "400x300", "-o", str(out)]) == 0
    view = make_view(scene_points(robot, [q]), 400, 300, azimuth=-35, elevation=18)
    im = np.asarray(Image.open(out).convert("L"), dtype=float)
    for point in (robot.points(q)[4], robot.points(q)[7]):  # mid-chain kink points
        (u, v), _, _ = (a[0] for a in view.project(point[None]))
        patch = im[int(v) - 3:int(v) + 4, int(u) - 3:int(u) + 4]
        assert patch.min() < 120, "no dark link pixels at the projected kink point"
    assert im[5:25, 350:395].min() > 200  # top-right corner stays background


def test_render_ik_all_overlays_silhouettes(tmp_path: Path) -> None:
    out = tmp_path / "ik.png"
    assert main(["render", "brodtmann-fig3-scara", "--q", "20", "40", "0", "30", "0", "0",
                 "--ik-all", "--size", "200x150", "-o", str(out)]) == 0
    assert out.stat().st_size > 0


def test_ik_all_legend_names_the_held_joint_of_a_redundant_arm() -> None:
    from r3kin.commands.render import _ik_silhouettes

    panda = r3kin.load("panda")
    sil = _ik_silhouettes(panda, np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6]))
    assert len(sil) > 8  # the self-motion, sampled
    labels = [s.label for s in sil]
    assert all(", panda_joint7 = " in lab for lab in labels)
    assert len(set(labels)) == len(labels)


def _write_protocol(robot: r3kin.Robot, path: Path, n: int) -> np.ndarray:
    """A motion protocol of ``n`` steps in the CSV layout of ``r3kin path`` (declared units)."""
    lo = np.array(_mid_q(robot))
    hi = lo * 0.5
    q_decl = lo + np.linspace(0.0, 1.0, n)[:, None] * (hi - lo)
    ls = robot.table.units.length_scale
    tcp = robot.fk(robot.to_si(q_decl))[:, :3, 3] / ls
    names = [f"q:{j}" for j in robot.joint_names]
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["step", "time", *names, "tcp_x", "tcp_y", "tcp_z", "deviation"])
        for i in range(n):
            w.writerow([i, 0.05 * i, *q_decl[i], *tcp[i], 1e-6 * i])
    return q_decl


def test_gif_has_one_frame_per_protocol_step(tmp_path: Path) -> None:
    from PIL import Image

    robot = r3kin.load("brodtmann-fig2")
    protocol = tmp_path / "motion.csv"
    _write_protocol(robot, protocol, 7)
    gif = tmp_path / "m.gif"
    assert main(["render", "brodtmann-fig2", "--path", str(protocol), "--size", "120x90",
                 "-o", str(gif)]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 7 and im.size == (120, 90)
        assert im.info.get("duration") == 50  # from the protocol's time column
    sub = tmp_path / "s.gif"
    assert main(["render", "brodtmann-fig2", "--path", str(protocol), "--every", "3",
                 "--size", "120x90", "-o", str(sub)]) == 0
    with Image.open(sub) as im:
        assert im.n_frames == 3  # steps 0, 3, 6


def test_protocol_csv_and_json_read_the_same(tmp_path: Path) -> None:
    from r3kin.render.protocol import read_protocol

    robot = r3kin.load("brodtmann-fig3-scara")
    csv_path = tmp_path / "m.csv"
    q_decl = _write_protocol(robot, csv_path, 5)
    ls = robot.table.units.length_scale
    doc = {"robot": robot.name, "units": {"length": "m", "angle": "rad"},
           "joint_names": list(robot.joint_names),
           "steps": [{"step": i, "time": 0.05 * i, "q": robot.to_si(q_decl[i]).tolist(),
                      "tcp": robot.fk(robot.to_si(q_decl[i]))[:3, 3].tolist(),
                      "deviation": 1e-6 * i * ls} for i in range(5)]}
    json_path = tmp_path / "m.json"
    json_path.write_text(json.dumps(doc))
    a, b = read_protocol(csv_path, robot), read_protocol(json_path, robot)
    np.testing.assert_allclose(a.q, q_decl * robot.to_si([1.0] * robot.dof), rtol=1e-12)
    np.testing.assert_allclose(a.q, b.q, rtol=1e-12)
    assert a.tcp is not None and b.tcp is not None and a.deviation is not None
    np.testing.assert_allclose(a.tcp, b.tcp, atol=1e-12)
    np.testing.assert_allclose(a.deviation, np.arange(5) * 1e-9)


def test_path_png_with_deviation(tmp_path: Path) -> None:
    from PIL import Image

    robot = r3kin.load("brodtmann-fig2")
    protocol = tmp_path / "motion.csv"
    _write_protocol(robot, protocol, 6)
    out = tmp_path / "p.png"
    assert main(["render", "brodtmann-fig2", "--path", str(protocol), "--deviation",
                 "--size", "300x200", "-o", str(out)]) == 0
    assert Image.open(out).size == (300, 200)


@pytest.mark.parametrize("argv, message", [
    (["--size", "12by9", "-o", "x.png"], "--size"),
    (["--q", "1", "2", "-o", "x.png"], "expected 8 joint values"),
    (["-o", "x.gif"], "--path"),
    (["-o", "x.jpg"], ".png, .svg or .gif"),
    (["--view", "10", "-o", "x.png"], "--view"),
    ([], "nothing to write"),
])
def test_render_errors_are_one_line(argv: list[str], message: str, tmp_path: Path,
                                    capsys: pytest.CaptureFixture[str],
                                    monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert main(["render", "brodtmann-fig2", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and err.startswith("r3kin render: error:")


# -- the HTML view --------------------------------------------------------------------------
def test_html_embeds_the_chain() -> None:
    from r3kin.render.html import chain_json, html_page

    robot = r3kin.load("brodtmann-fig3-scara")
    data = chain_json(robot)
    assert [j["name"] for j in data["joints"]] == list(robot.joint_names)
    np.testing.assert_allclose([r["u"] for r in data["rows"]], robot.chain.u)
    np.testing.assert_allclose([r["length"] for r in data["rows"]], robot.chain.length)
    page = html_page(robot)
    assert 'id="tcp"' in page and "<script src" not in page and "http" not in page.lower()


def _chromium(args: list[str], profile: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={profile}", *args],
        capture_output=True, text=True, timeout=60, check=False)


def _tcp_in_page(html_file: Path, query: str, profile: Path) -> np.ndarray:
    """TCP pose (4, 4) the page computed, read from the dumped DOM."""
    url = html_file.resolve().as_uri() + query
    res = _chromium(["--run-all-compositor-stages-before-draw", "--dump-dom", url], profile)
    import re

    m = re.search(r'<span id="tcp" data-m="([^"]*)" data-r="([^"]*)"', res.stdout)
    assert m, f"no TCP span in the dumped DOM: {res.stderr[-500:]}"
    pose = np.eye(4)
    pose[:3, 3] = json.loads(m.group(1))
    pose[:3, :3] = json.loads(m.group(2))
    return pose


def _odd_robot(tmp_path: Path) -> tuple[str, list[float]]:
    """A table file with what the paper robots lack: signs -1, offsets, a rotary+telescope
    row, a skewed fixed row, an offset base and turned tool axes (mm / deg)."""
    from r3kin.table import JointSpec, NvoTable, Row, Units

    rows = (
        Row.telescope((1, 0, 0), 0.0, "x", limits=(-500, 1000), sign=-1, offset=100),
        Row.rotary((0, 0, 1), 200, "j1", limits=(-170, 170), sign=-1, offset=17),
        Row.rotary((0, 1, 0), 100, "j2", limits=(-170, 170), offset=-11),
        Row.fixed((0.6, 0, 0.8), 400),
        Row((0, 0, 1), 300, "rotary+telescope",
            (JointSpec("j3", "rotary", (-170, 170), 1, 5), JointSpec("s3", "telescope",
                                                                  (-100, 200), -1, 50))),
        Row.rotary((1, 0, 0), 0, "j4", limits=(-170, 170), sign=-1),
    )
    table = NvoTable(rows, units=Units("mm", "deg"), base=(100, -200, 50),
                     tool_axes=((0, 1, 0), (-1, 0, 0), (0, 0, 1)), name="odd")
    path = tmp_path / "odd.toml"
    r3kin.Robot(table).save(path)
    return str(path), [300, 40, -25, 60, 80, 35]


@pytest.mark.skipif(not Path(CHROMIUM).exists() or shutil.which(CHROMIUM) is None,
                    reason="headless chromium (/usr/bin/chromium) is not installed")
@pytest.mark.parametrize("name, q", [
    ("brodtmann-fig2", [10, 20, 30, 40, 50, 60, 70, 80]),
    ("brodtmann-fig3-scara", [20, -40, 35, 60, 15, -25]),  # with a rotary+telescope row
    ("odd", []),
])
def test_html_view_in_headless_chromium(name: str, q: list[float], tmp_path: Path) -> None:
    from PIL import Image

    if name == "odd":
        name, q = _odd_robot(tmp_path)
    robot = r3kin.load(name)
    page = tmp_path / "view.html"
    assert main(["render", name, "--html", str(page)]) == 0
    at_zero = _tcp_in_page(page, "", tmp_path / "p0")
    np.testing.assert_allclose(at_zero, robot.fk(robot.zero()), atol=1e-9, rtol=0)
    moved = _tcp_in_page(page, "?q=" + ",".join(map(str, q)), tmp_path / "p1")
    expected = robot.fk(robot.to_si(q))
    assert np.linalg.norm(moved[:3, 3] - at_zero[:3, 3]) > 1e-3, "the joints did not move the TCP"
    np.testing.assert_allclose(moved, expected, atol=1e-9, rtol=0)
    # the fragment form works too, and the page draws something
    shot = tmp_path / "shot.png"
    res = _chromium(["--window-size=900,600", f"--screenshot={shot}",
                     page.resolve().as_uri() + "#q=" + ",".join(map(str, q))], tmp_path / "p2")
    assert shot.exists(), res.stderr[-500:]
    im = np.asarray(Image.open(shot).convert("L"), dtype=float)
    canvas = im[:, : im.shape[1] - 300]  # left of the slider panel
    assert canvas.std() > 5 and (canvas < 100).mean() > 0.001, "blank canvas"
    assert math.isfinite(float(canvas.mean()))


def test_render_target_puts_that_point_at_the_image_centre(tmp_path: Path) -> None:
    from PIL import Image

    # arm bent into an L: the centre of its bounding box is empty, A (the base) is not
    q = ["--q", "0", "90", "-90", "0", "0", "0", "0", "0", "--view=-35,18,3000", "--size",
         "200x150"]
    out = tmp_path / "target.png"
    centre = (slice(65, 86), slice(90, 111))
    assert main(["render", "brodtmann-fig2", *q, "-o", str(out)]) == 0
    assert np.asarray(Image.open(out).convert("L"))[centre].min() == 255
    assert main(["render", "brodtmann-fig2", *q, "--target=0,0,0", "-o", str(out)]) == 0
    assert np.asarray(Image.open(out).convert("L"))[centre].min() < 120
    assert main(["render", "brodtmann-fig2", "--target", "0,0", "-o", str(out)]) == 2


def test_camera_inside_the_scene_clips_instead_of_failing(tmp_path: Path) -> None:
    from PIL import Image

    # 300 mm from the bounding-box centre of a 2.5 m arm: much of it is behind the camera
    out = tmp_path / "near.png"
    assert main(["render", "brodtmann-fig2", "--q", "0", "30", "60", "0", "45", "0", "30", "0",
                 "--view=20,5,300", "--labels", "--size", "160x120", "-o", str(out)]) == 0
    assert Image.open(out).size == (160, 120)


def test_gif_of_a_standing_robot_still_has_one_frame_per_step(tmp_path: Path) -> None:
    from PIL import Image

    robot = r3kin.load("brodtmann-fig3-scara")
    names = [f"q:{j}" for j in robot.joint_names]
    protocol = tmp_path / "still.csv"
    with protocol.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["step", "time", *names])
        for i in range(4):
            w.writerow([i, 0.1 * i, *([10.0] * robot.dof)])
    gif = tmp_path / "still.gif"
    assert main(["render", "brodtmann-fig3-scara", "--path", str(protocol), "--fps", "5",
                 "--size", "100x80", "-o", str(gif)]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 4 and im.info.get("duration") == 200
