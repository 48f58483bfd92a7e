"""orientation.plot: the example scripts render, and what is drawn is the mathematics.

The drawn data are read back from the artists and checked against independent
computations: scipy for Euler interpolation and rigid transforms, closed forms for the
wrap times, the gimbal-lock distance and the stereographic projection's inverse.
"""

from __future__ import annotations

import math
import runpy
import subprocess
import sys
from pathlib import Path

import matplotlib
import matplotlib.image
import matplotlib.pyplot as plt
import matplotlib.text
import numpy as np
import pytest
from matplotlib.colors import to_rgb
from scipy.spatial.transform import RigidTransform as SciRigidTransform
from scipy.spatial.transform import Rotation as SciRotation

from orientation import Rotation
from orientation import plot

from .conftest import EPS64

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("plot_*.py"))
CONVENTION = "active rotation of column vectors: v\u2032 = R v"


@pytest.fixture(scope="module", autouse=True)
def agg_backend():
    """Render off screen for this module only, and put the backend back afterwards."""
    previous = matplotlib.get_backend()
    plt.switch_backend("Agg")
    yield
    plt.close("all")
    plt.switch_backend(previous)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def legend_texts(fig) -> str:
    texts = []
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None:
            texts += [legend.get_title().get_text()] + [t.get_text() for t in legend.get_texts()]
    return "\n".join(texts)


def runs(values: np.ndarray) -> list[np.ndarray]:
    """The rows between NaN rows: the pieces matplotlib draws of a line with breaks."""
    values = values.reshape(len(values), -1)
    out, start = [], 0
    for k in np.flatnonzero(np.isnan(values).any(axis=1)):
        out.append(values[start:k])
        start = k + 1
    return [*out, values[start:]]


# -- the package and its optional dependency ----------------------------------------------------


def _python(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_import_orientation_does_not_import_matplotlib():
    done = _python(
        "import sys, orientation\n"
        "orientation.Rotation.random(3, rng=0).as_euler('ZYX')\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('matplotlib', 'mpl_toolkits')))"
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"


def test_plot_without_matplotlib_says_how_to_install_it():
    done = _python(
        "import sys\n"
        "sys.modules['matplotlib'] = None  # as if it were not installed\n"
        "try:\n"
        "    import orientation.plot\n"
        "except ImportError as e:\n"
        "    print(e)\n"
        "else:\n"
        "    print('imported')"
    )
    assert done.returncode == 0, done.stderr
    assert "pip install orientation[plot]" in done.stdout


# -- the example scripts -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def examples(tmp_path_factory, agg_backend):
    """Each example script run as ``python examples/plot_x.py OUT.png``: its globals and image."""
    out_dir = tmp_path_factory.mktemp("examples")
    ran = {}
    argv = sys.argv
    try:
        for script in EXAMPLES:
            image = out_dir / f"{script.stem}.png"
            sys.argv = [str(script), str(image)]
            ran[script.stem] = (runpy.run_path(str(script), run_name="__main__"), image)
    finally:
        sys.argv = argv
    return ran


def test_there_is_an_example_for_every_function():
    names = {p.stem for p in EXAMPLES}
    assert names == {"plot_frame", "plot_trajectory", "plot_euler", "plot_interpolations", "plot_hypersphere"}


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_example_writes_an_image_that_is_not_blank(examples, name):
    _, image = examples[name]
    pixels = matplotlib.image.imread(image)[..., :3]
    assert pixels.shape[0] >= 400 and pixels.shape[1] >= 400
    ink = (pixels < 0.9).any(axis=-1)  # anything but white and the lightest greys
    assert 0.03 < ink.mean() < 0.6
    colourful = np.ptp(pixels, axis=-1) > 0.3  # far from grey: the data, not the axes
    assert colourful.mean() > 0.002
    levels = (pixels * 15).round().astype(np.int64)
    assert np.count_nonzero(np.bincount((levels @ [256, 16, 1]).ravel())) > 40  # colours in 16 levels


@pytest.mark.parametrize("name", [p.stem for p in EXAMPLES])
def test_example_legends_name_the_convention(examples, name):
    env, _ = examples[name]
    text = legend_texts(env["fig"])
    assert CONVENTION in text or "p = (x, y, z) / (1 + w)" in text
    expected = {
        "plot_frame": ["body axes = columns of R", "x: R[:, 0]", "y: R[:, 1]", "z: R[:, 2]"],
        "plot_trajectory": ["body axes = columns of R", "\u03b8 n: angle \u03b8 about axis n", "one rotation"],
        "plot_euler": ["ZYX intrinsic: R = Rz(\u03c61) Ry(\u03c62) Rx(\u03c63)", "gimbal lock"],
        "plot_interpolations": ["Euler ZYX (intrinsic)", "Euler ZXZ (intrinsic)", "slerp, the long way"],
        "plot_hypersphere": ["q = (w, x, y, z)", "\u2212q, the same rotation", "w = 0, the half turns"],
    }[name]
    for words in expected:
        assert words in text


def test_frame_example_draws_red_green_and_blue_arrows(examples):
    _, image = examples["plot_frame"]
    pixels = matplotlib.image.imread(image)[..., :3]
    for colour in plot.AXIS_COLORS:
        near = np.abs(pixels - np.array(to_rgb(colour))).max(axis=-1) < 0.08
        assert near.sum() > 200, colour


def test_an_example_shows_a_window_without_an_output_file(monkeypatch):
    shown = []
    monkeypatch.setattr(plt, "show", lambda *a, **k: shown.append(True))
    monkeypatch.setattr(sys, "argv", [str(EXAMPLES[0])])
    runpy.run_path(str(EXAMPLES[0]), run_name="__main__")
    assert shown == [True]


# -- frame -----------------------------------------------------------------------------------------


def test_frame_arrows_are_the_matrix_columns_at_the_positions(rng):
    r = Rotation.random((2, 3), rng=rng)
    positions = rng.normal(size=(2, 3, 3))
    drawn = plot.frame(r, positions, length=0.7)
    matrices = r.as_matrix().reshape(-1, 3, 3)
    assert len(drawn.arrows) == 6
    for i, triple in enumerate(drawn.arrows):
        for j, arrow in enumerate(triple):
            np.testing.assert_array_equal(arrow.start, positions.reshape(-1, 3)[i])
            direction = (arrow.end - arrow.start) / 0.7
            np.testing.assert_allclose(direction, matrices[i][:, j], rtol=0, atol=8 * EPS64)
            # the same as the world axis e_j rotated actively
            np.testing.assert_allclose(direction, r.reshape(-1)[i].apply(np.eye(3)[j]), rtol=0, atol=8 * EPS64)
            rgb = to_rgb(arrow.get_edgecolor())
            assert int(np.argmax(rgb)) == (0, 1, 2)[j]  # x red, y green, z blue
    texts = [t.get_text() for t in drawn.legend.get_texts()]
    assert texts == ["x: R[:, 0]", "y: R[:, 1]", "z: R[:, 2]"]
    assert CONVENTION in drawn.legend.get_title().get_text()
    drawn.ax.figure.canvas.draw()  # the arrows project and render


def test_frame_of_a_rigid_transform_stands_at_its_translation(rng):
    rotations = SciRotation.random(4, rng=rng)
    translations = rng.normal(size=(4, 3))
    transform = SciRigidTransform.from_components(translations, rotations)
    drawn = plot.frame(transform)
    for i, triple in enumerate(drawn.arrows):
        for j, arrow in enumerate(triple):
            np.testing.assert_allclose(arrow.start, translations[i], rtol=0, atol=4 * EPS64)
            np.testing.assert_allclose(arrow.end - arrow.start, rotations[i].as_matrix()[:, j], rtol=0, atol=8 * EPS64)
    with pytest.raises(ValueError, match="carries its own positions"):
        plot.frame(transform, [0, 0, 0])


def test_frame_draws_on_a_given_axes_and_grows_its_limits():
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    first = plot.frame(Rotation.identity(), ax=ax)
    second = plot.frame(Rotation.from_axis_angle([0, 0, 1], 90, degrees=True), [5.0, 0.0, 0.0], ax=ax, legend=False)
    assert first.ax is ax and second.ax is ax and second.legend is None
    assert ax.get_xlim()[1] >= 5.0
    np.testing.assert_allclose(second.arrows[0][0].end, [5.0, 1.0, 0.0], rtol=0, atol=4 * EPS64)


def test_frame_rejects_bad_input():
    r = Rotation.identity(3)
    with pytest.raises(TypeError, match="3D axes"):
        plot.frame(r, ax=plt.figure().add_subplot())
    with pytest.raises(TypeError, match="matplotlib Axes"):
        plot.frame(r, ax="not an axes")
    with pytest.raises(TypeError, match="Rotation"):
        plot.frame([[1, 0, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match=r"positions of shape \(\.\.\., 3\), got \(3, 2\)"):
        plot.frame(r, np.zeros((3, 2)))
    with pytest.raises(ValueError, match=r"broadcasts with the rotations' \(3,\)"):
        plot.frame(r, np.zeros((4, 3)))
    with pytest.raises(ValueError, match="finite positions"):
        plot.frame(r, [np.nan, 0, 0])
    with pytest.raises(ValueError, match="positive finite arrow length"):
        plot.frame(r, length=0.0)


# -- trajectory ------------------------------------------------------------------------------------


def tumbling(steps: int = 400) -> tuple[Rotation, np.ndarray]:
    t = np.linspace(0.0, 7.0, steps)
    r = Rotation.from_axis_angle([0, 0, 1], 0.8 * t) * Rotation.from_axis_angle([1, 0, 0], 1.0)
    return r * Rotation.from_axis_angle([0, 0, 1], 1.3 * t), t


def test_trajectory_traces_are_the_body_axes_on_the_unit_sphere():
    r, t = tumbling(120)
    drawn = plot.trajectory(r, t)
    columns = r.as_matrix()
    assert len(drawn.traces) == 3
    for j, trace in enumerate(drawn.traces):
        points = np.stack(trace.get_data_3d(), axis=-1)
        np.testing.assert_allclose(points, columns[:, :, j], rtol=0, atol=4 * EPS64)
        np.testing.assert_allclose(np.linalg.norm(points, axis=-1), 1.0, rtol=0, atol=8 * EPS64)
        assert int(np.argmax(to_rgb(trace.get_color()))) == j
    only_z = plot.trajectory(r, ax=(plt.figure().add_subplot(projection="3d"), None), body_axes="z")
    assert only_z.ball_ax is None and only_z.rotvec_path is None and len(only_z.traces) == 1
    np.testing.assert_allclose(np.stack(only_z.traces[0].get_data_3d(), axis=-1), columns[:, :, 2], atol=4 * EPS64)


def check_rotvec_path(r: Rotation, path: np.ndarray, antipodes: np.ndarray) -> int:
    """The drawn rotation-vector path stays in the ball, draws no chord through it, and breaks
    only at antipodal boundary points that are one rotation between two samples; returns
    the number of breaks."""
    finite = path[~np.isnan(path).any(axis=1)]
    assert (np.linalg.norm(finite, axis=1) <= math.pi * (1 + 4 * EPS64)).all()
    pieces = runs(path)
    for piece in pieces:
        # each drawn segment is short: at most twice the rotation angle between its ends
        # (the rotation-vector map stretches distances by at most pi/2, at the boundary)
        steps = np.linalg.norm(np.diff(piece, axis=0), axis=1)
        angles = Rotation.from_rotvec(piece[1:]).angle_to(Rotation.from_rotvec(piece[:-1]))
        assert (steps <= 2 * angles + 64 * EPS64).all()
    # inside the pieces, the samples in order, once each; at each end of a break one point more
    last = len(pieces) - 1
    inner = [piece[(1 if i else 0) : len(piece) - (1 if i < last else 0)] for i, piece in enumerate(pieces)]
    np.testing.assert_allclose(np.concatenate(inner), r.as_rotvec(), rtol=0, atol=4 * EPS64)
    pairs = [(a[-1], b[0]) for a, b in zip(pieces, pieces[1:])]
    np.testing.assert_array_equal(antipodes, np.reshape(pairs, (-1, 3)))
    sample = np.cumsum([len(piece) for piece in inner]) - 1  # the last sample before each break
    for (leave, enter), k in zip(pairs, sample):
        np.testing.assert_array_equal(leave, -enter)
        assert abs(np.linalg.norm(leave) - math.pi) <= 8 * EPS64
        one = Rotation.from_rotvec(leave)
        assert bool(one.approx_equal(Rotation.from_rotvec(enter), atol=16 * EPS64))
        # the crossing lies on the geodesic between the samples either side
        before, after = r[k], r[k + 1]
        detour = float(one.angle_to(before) + one.angle_to(after) - before.angle_to(after))
        assert abs(detour) <= 64 * EPS64
    return len(pairs)


def test_rotvec_path_of_a_spin_breaks_at_each_half_turn():
    # a spin about a fixed axis by 0 to 5.5 pi passes a half turn at pi, 3 pi and 5 pi
    axis = np.array([1.0, 2.0, 2.0]) / 3.0
    angles = np.linspace(0.0, 5.5 * math.pi, 97)
    r = Rotation.from_axis_angle(axis, angles)
    drawn = plot.trajectory(r)
    path = np.stack(drawn.rotvec_path.get_data_3d(), axis=-1)
    antipodes = np.stack(drawn.antipodes.get_data_3d(), axis=-1)
    assert check_rotvec_path(r, path, antipodes) == 3
    # the half turns are about the spin's axis: the points are +-pi times it
    np.testing.assert_allclose(np.abs(antipodes @ axis), math.pi, rtol=0, atol=16 * EPS64)
    texts = [t.get_text() for t in drawn.ball_ax.texts]
    assert sorted(texts) == ["1", "1", "2", "2", "3", "3"]


def test_rotvec_path_of_a_tumbling_body_stays_in_the_ball():
    r, t = tumbling()
    drawn = plot.trajectory(r, t, ax=(None, plt.figure().add_subplot(projection="3d")))
    assert drawn.sphere_ax is None and drawn.traces == ()
    path = np.stack(drawn.rotvec_path.get_data_3d(), axis=-1)
    antipodes = np.stack(drawn.antipodes.get_data_3d(), axis=-1)
    # the oracle for the count: consecutive samples on either side of a half turn
    q = r.as_quat()
    q = q * np.sign(q[:, :1])
    expected = int((np.einsum("ij,ij->i", q[1:], q[:-1]) < 0).sum())
    assert expected >= 2
    assert check_rotvec_path(r, path, antipodes) == expected
    assert "one rotation" in legend_texts(drawn.ball_ax.figure)


def test_trajectory_rejects_bad_input():
    r, t = tumbling(10)
    with pytest.raises(ValueError, match=r"shape \(T,\) with T >= 2, got \(\)"):
        plot.trajectory(r[0])
    with pytest.raises(TypeError, match="orientation.Rotation"):
        plot.trajectory(r.as_quat())
    with pytest.raises(ValueError, match=r"times of shape \(10,\)"):
        plot.trajectory(r, t[:-1])
    with pytest.raises(ValueError, match="strictly increasing"):
        plot.trajectory(r, t[::-1])
    with pytest.raises(ValueError, match="body_axes"):
        plot.trajectory(r, body_axes="xw")
    with pytest.raises(TypeError, match="pair"):
        plot.trajectory(r, ax=plt.figure().add_subplot(projection="3d"))
    with pytest.raises(TypeError, match="3D axes"):
        plot.trajectory(r, ax=(plt.figure().add_subplot(), None))
    with pytest.raises(ValueError, match="at least one"):
        plot.trajectory(r, ax=(None, None))


# -- euler -----------------------------------------------------------------------------------------


def line_xy(line) -> tuple[np.ndarray, np.ndarray]:
    x, y = line.get_data()
    return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)


def test_euler_breaks_each_wrap_at_the_time_it_reaches_180_degrees():
    # yaw at 37 degrees per second: as_euler's yaw reaches 180 at t = 180 / 37 and 540 / 37
    t = np.linspace(0.0, 20.0, 301)
    yaw = 37.0 * t
    r = Rotation.from_euler("ZYX", np.stack([yaw, np.full_like(t, 20.0), np.full_like(t, 10.0)], axis=-1), degrees=True)
    drawn = plot.euler(r, "ZYX", t, degrees=True)
    x, y = line_xy(drawn.lines[0])
    gaps = np.flatnonzero(np.isnan(y))
    assert len(gaps) == 2
    for gap, when in zip(gaps, (180.0 / 37.0, 540.0 / 37.0)):
        # up to +180 at the crossing time, a break, on from -180 at the same time
        np.testing.assert_allclose(x[gap - 1 : gap + 2], when, rtol=0, atol=64 * EPS64 * 20)
        np.testing.assert_allclose(y[[gap - 1, gap + 1]], [180.0, -180.0], rtol=0, atol=0)
        # between the two samples either side of the crossing time
        assert t[t < when][-1] == x[gap - 2] and t[t > when][0] == x[gap + 2]
    # every piece of the line lies on a line of the true rate: no vertical line anywhere
    for piece in runs(np.stack([x, y], axis=-1)):
        assert np.ptp(piece[:, 1] - 37.0 * piece[:, 0]) <= 64 * EPS64 * 740
    for line, value in zip(drawn.lines[1:], (20.0, 10.0)):
        x, y = line_xy(line)
        np.testing.assert_array_equal(x, t)
        np.testing.assert_allclose(y, value, rtol=0, atol=64 * EPS64 * 180)


def test_euler_unwrapped_is_the_continuous_angle():
    t = np.linspace(0.0, 20.0, 301)
    yaw = 40.0 * t
    r = Rotation.from_euler("ZYX", np.stack([yaw, np.full_like(t, 20.0), np.full_like(t, 10.0)], axis=-1), degrees=True)
    drawn = plot.euler(r, "ZYX", t, degrees=True, unwrap=True)
    x, y = line_xy(drawn.lines[0])
    np.testing.assert_array_equal(x, t)
    np.testing.assert_allclose(y, yaw, rtol=0, atol=64 * EPS64 * 800)
    assert drawn.ax.get_ylim()[1] >= 800.0


def test_euler_breaks_without_a_wrap_where_the_angles_jump_past_the_lock():
    # pitch 60 -> 120 degrees: past 90, as_euler gives (yaw + 180, 180 - pitch, roll + 180),
    # so yaw and roll jump by a half turn between the samples either side of 90
    t = np.linspace(0.0, 1.0, 40)
    pitch = 60.0 + 60.0 * t
    r = Rotation.from_euler("ZYX", np.stack([np.full_like(t, 30.0), pitch, np.full_like(t, 10.0)], axis=-1), degrees=True)
    drawn = plot.euler(r, "ZYX", t, degrees=True)
    k = np.flatnonzero(pitch < 90.0)[-1]
    for line, before, after in ((drawn.lines[0], 30.0, -150.0), (drawn.lines[2], 10.0, -170.0)):
        x, y = line_xy(line)
        assert np.flatnonzero(np.isnan(y)).tolist() == [k + 1]
        np.testing.assert_array_equal(np.delete(x, k + 1), t)  # no point inserted
        np.testing.assert_allclose(y[: k + 1], before, rtol=0, atol=64 * EPS64 * 180)
        np.testing.assert_allclose(y[k + 2 :], after, rtol=0, atol=64 * EPS64 * 180)
    x, y = line_xy(drawn.lines[1])  # the pitch turns back at 90: one line
    np.testing.assert_array_equal(x, t)
    np.testing.assert_allclose(y, 90.0 - np.abs(90.0 - pitch), rtol=0, atol=64 * EPS64 * 180)
    # shading: 1 - distance / 15 degrees where the distance 90 - |pitch| is below 15
    strength = np.asarray(drawn.shading.get_array(), dtype=np.float64).ravel()
    np.testing.assert_allclose(strength, np.clip(1.0 - np.abs(90.0 - pitch) / 15.0, 0.0, 1.0), rtol=0, atol=64 * EPS64)
    assert strength.max() > 0.9 and (strength == 0).sum() > 10
    colours = drawn.shading.to_rgba(strength)
    assert (np.diff(colours[np.argsort(strength), 3]) >= 0).all()  # darker the closer


def test_euler_in_radians_and_proper_sequences(rng):
    t = np.linspace(0.0, 2.0, 50)
    r = Rotation.from_rotvec(t[:, None] * np.array([0.5, -1.0, 2.0]))
    drawn = plot.euler(r, "zxz", t)
    assert drawn.ax.get_ylim() == pytest.approx((-1.05 * math.pi, 1.05 * math.pi))
    texts = legend_texts(drawn.ax.figure)
    assert "ZXZ extrinsic: R = Rz(\u03c63) Rx(\u03c62) Rz(\u03c61)" in texts
    assert "\u03c61 about fixed z" in texts and "0 or \u03c0" in texts
    drawn.ax.figure.canvas.draw()
    labels = {label.get_text() for label in drawn.ax.get_yticklabels()}
    assert {"\u2212\u03c0", "\u03c0/2", "0"} <= labels
    # away from wraps and jumps the lines are as_euler's angles
    angles = r.as_euler("zxz", gimbal="ignore")
    for i, line in enumerate(drawn.lines):
        x, y = line_xy(line)
        if not np.isnan(y).any():
            np.testing.assert_allclose(y, angles[:, i], rtol=0, atol=0)


def test_euler_rejects_bad_input():
    t = np.linspace(0.0, 1.0, 5)
    r = Rotation.from_rotvec(t[:, None] * np.array([0.5, -1.0, 2.0]))
    with pytest.raises(TypeError, match="2D axes"):
        plot.euler(r, "ZYX", ax=plt.figure().add_subplot(projection="3d"))
    with pytest.raises(ValueError, match="three-axis"):
        plot.euler(r, "ZY")
    with pytest.raises(ValueError, match="lock_threshold"):
        plot.euler(r, "ZYX", lock_threshold=-1.0)
    with pytest.raises(ValueError, match=r"times of shape \(5,\)"):
        plot.euler(r, "ZYX", np.arange(4.0))
    with pytest.raises(ValueError, match="finite times"):
        plot.euler(r, "ZYX", [0, 1, 2, 3, np.nan])


# -- compare_interpolations ------------------------------------------------------------------------


def scipy_euler_path(a: Rotation, b: Rotation, seq: str, t: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, SciRotation]:
    """Euler interpolation by scipy and numpy alone: each angle the short way round."""
    ea, eb = (SciRotation.from_matrix(r.as_matrix()).as_euler(seq) for r in (a, b))
    d = (eb - ea + math.pi) % (2 * math.pi) - math.pi
    path = SciRotation.from_euler(seq, ea + t[:, None] * d)
    return path.apply(u), path


def test_compare_interpolations_draws_euler_paths_as_scipy_computes_them():
    a = Rotation.from_euler("ZYX", [-40, 50, 30], degrees=True)
    b = Rotation.from_euler("ZYX", [120, -20, -60], degrees=True)
    drawn = plot.compare_interpolations(a, b, seqs=("ZYX", "xyz", "xzy", "ZXZ"), axis="x", steps=101)
    assert set(drawn.paths) == {"ZYX", "xyz", "xzy", "ZXZ", "slerp short", "slerp long"} == set(drawn.speeds)
    t = np.linspace(0.0, 1.0, 101)
    for seq in ("ZYX", "xyz", "xzy", "ZXZ"):
        expected, path = scipy_euler_path(a, b, seq, t, np.array([1.0, 0.0, 0.0]))
        points = np.stack(drawn.paths[seq].get_data_3d(), axis=-1)
        np.testing.assert_allclose(points, expected, rtol=0, atol=64 * EPS64)
        speed = (path[1:] * path[:-1].inv()).magnitude() / np.diff(t)
        x, y = drawn.speeds[seq].get_data()
        np.testing.assert_allclose(x, (t[1:] + t[:-1]) / 2, rtol=0, atol=EPS64)
        # steps of about 1/50 rad: the angles carry a few eps over 1/50 of relative error
        np.testing.assert_allclose(y, speed, rtol=1024 * EPS64)
    # intrinsic ZYX and extrinsic xyz are one sequence (R = Rz Ry Rx); the others differ
    # from it, from each other and from the geodesic
    middle = {k: np.stack(line.get_data_3d(), axis=-1)[50] for k, line in drawn.paths.items()}
    np.testing.assert_allclose(middle["ZYX"], middle["xyz"], rtol=0, atol=64 * EPS64)
    apart = [middle[k] for k in ("ZYX", "xzy", "ZXZ", "slerp short")]
    assert min(np.linalg.norm(p - q) for i, p in enumerate(apart) for q in apart[i + 1 :]) > 0.05
    texts = legend_texts(drawn.sphere_ax.figure)
    assert "Euler XYZ (extrinsic)" in texts and "Euler XZY (extrinsic)" in texts and CONVENTION in texts


def test_compare_interpolations_slerp_turns_at_the_constant_angle_between_the_ends():
    # b is a turned by 1.2 rad about a body axis: the short way is 1.2 rad, the long 2 pi - 1.2
    a = Rotation.from_euler("ZYX", [10, 20, 30], degrees=True)
    b = a * Rotation.from_axis_angle([0.0, 0.6, 0.8], 1.2)
    drawn = plot.compare_interpolations(a, b, steps=51, axis=[0.0, 0.0, 3.0])
    for key, speed in (("slerp short", 1.2), ("slerp long", 2 * math.pi - 1.2)):
        _, y = drawn.speeds[key].get_data()
        np.testing.assert_allclose(y, speed, rtol=512 * EPS64)
        points = np.stack(drawn.paths[key].get_data_3d(), axis=-1)
        np.testing.assert_allclose(np.linalg.norm(points, axis=-1), 1.0, rtol=0, atol=8 * EPS64)
        np.testing.assert_allclose(points[[0, -1]], [a.as_matrix()[:, 2], b.as_matrix()[:, 2]], rtol=0, atol=16 * EPS64)
    in_degrees = plot.compare_interpolations(a, b, steps=51, degrees=True, ax=(None, plt.figure().add_subplot()))
    assert in_degrees.sphere_ax is None and in_degrees.paths == {}
    np.testing.assert_allclose(in_degrees.speeds["slerp short"].get_data()[1], math.degrees(1.2), rtol=512 * EPS64)
    assert "degrees" in in_degrees.speed_ax.get_ylabel()


def test_compare_interpolations_rejects_bad_input():
    a, b = Rotation.identity(), Rotation.from_rotvec([0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match=r"a single rotation, shape \(\), got \(2,\)"):
        plot.compare_interpolations(Rotation.identity(2), b)
    with pytest.raises(TypeError, match="orientation.Rotation"):
        plot.compare_interpolations(a, [1, 0, 0, 0])
    with pytest.raises(ValueError, match="non-empty sequence"):
        plot.compare_interpolations(a, b, seqs="ZYX")
    with pytest.raises(ValueError, match="three-axis"):
        plot.compare_interpolations(a, b, seqs=("ZY",))
    with pytest.raises(ValueError, match="steps"):
        plot.compare_interpolations(a, b, steps=2)
    with pytest.raises(ValueError, match="body axis"):
        plot.compare_interpolations(a, b, axis="w")
    with pytest.raises(ValueError, match="non-zero 3-vector"):
        plot.compare_interpolations(a, b, axis=[0, 0, 0])
    with pytest.raises(TypeError, match="2D axes"):
        plot.compare_interpolations(a, b, ax=(None, plt.figure().add_subplot(projection="3d")))


# -- hypersphere -----------------------------------------------------------------------------------


def inverse_stereographic(p: np.ndarray) -> np.ndarray:
    """The unit quaternion (w, x, y, z) that projects from w = -1 to the point p."""
    s = np.einsum("...i,...i->...", p, p)[..., None]
    return np.concatenate([(1 - s) / (1 + s), 2 * p / (1 + s)], axis=-1)


def test_hypersphere_points_project_back_to_q_and_minus_q(rng):
    q = rng.normal(size=(200, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    drawn = plot.hypersphere(q, radius=3.0)
    for artist, sign in ((drawn.q_points, 1.0), (drawn.minus_points, -1.0)):
        p = np.stack(artist.get_data_3d(), axis=-1)
        w = sign * q[:, 0]
        # |p| = sqrt((1 - w) / (1 + w)): the points farther than the radius are left out
        hidden = np.sqrt((1 - w) / (1 + w)) > 3.0
        assert hidden.any() and not hidden.all()
        np.testing.assert_array_equal(np.isnan(p).any(axis=-1), hidden)
        np.testing.assert_allclose(inverse_stereographic(p[~hidden]), sign * q[~hidden], rtol=0, atol=64 * EPS64)
    plus = np.stack(drawn.q_points.get_data_3d(), axis=-1)
    minus = np.stack(drawn.minus_points.get_data_3d(), axis=-1)
    # for w >= 0 the point is the rotation's MRP, and -q's is its shadow -p / |p|^2
    front = (q[:, 0] >= 0) & ~np.isnan(minus).any(axis=-1)
    mrp = Rotation.from_quat(q[front]).as_mrp()
    np.testing.assert_allclose(plus[front], mrp, rtol=0, atol=8 * EPS64)
    shadow = -mrp / np.einsum("ij,ij->i", mrp, mrp)[:, None]
    np.testing.assert_allclose(minus[front], shadow, rtol=32 * EPS64)
    hidden_count = int(np.isnan(plus).any(axis=-1).sum() + np.isnan(minus).any(axis=-1).sum())
    assert f"({hidden_count} beyond |p| = 3)" in legend_texts(drawn.ax.figure)
    # each pair is joined through the origin
    joins = runs(np.stack(drawn.pairs.get_data_3d(), axis=-1))
    assert len(joins) == 201 and all(len(j) == 2 for j in joins[:-1])
    cross = np.cross(joins[0][0], joins[0][1])
    assert np.linalg.norm(cross) <= 64 * EPS64 and np.dot(joins[0][0], joins[0][1]) <= 0


def test_hypersphere_of_rotations_keeps_their_signs_and_layouts():
    r = Rotation.from_quat([[-0.5, 0.5, 0.5, 0.5], [1.0, 0.0, 0.0, 0.0]])
    drawn = plot.hypersphere(r)
    np.testing.assert_allclose(np.stack(drawn.q_points.get_data_3d(), axis=-1), [[1, 1, 1], [0, 0, 0]], rtol=0, atol=0)
    minus = np.stack(drawn.minus_points.get_data_3d(), axis=-1)
    np.testing.assert_allclose(minus[0], [-1 / 3, -1 / 3, -1 / 3], rtol=0, atol=4 * EPS64)
    assert np.isnan(minus[1]).all()  # -1 is the projection's pole, at infinity
    xyzw = plot.hypersphere([0.5, 0.5, 0.5, -0.5], scalar_first=False, ax=drawn.ax, color="tab:orange", label="again")
    np.testing.assert_allclose(np.stack(xyzw.q_points.get_data_3d(), axis=-1), [[1, 1, 1]], rtol=0, atol=0)
    guides = [c for c in drawn.ax.get_children() if c.get_gid() == "orientation.plot.hypersphere guides"]
    assert len(guides) == 2  # the unit sphere and the origin, once
    assert "q: again" in legend_texts(drawn.ax.figure)


def test_hypersphere_rejects_bad_input():
    with pytest.raises(ValueError, match=r"\(\.\.\., 4\)"):
        plot.hypersphere(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="view radius"):
        plot.hypersphere([1.0, 0.0, 0.0, 0.0], radius=1.0)
    with pytest.raises(TypeError, match="3D axes"):
        plot.hypersphere([1.0, 0.0, 0.0, 0.0], ax=plt.figure().add_subplot())


# -- stored images ---------------------------------------------------------------------------------
# Regression guards, not oracles: Agg renders these byte for byte alike from run to run; text is
# hidden so that fonts and their hinting do not count. After a deliberate change of the
# pictures (or a matplotlib that draws differently), look at the new ones and store them:
#     python -c "from tests.test_plot import store_reference_images as s; s()"

IMAGES = Path(__file__).parent / "images"


def _reference_euler():
    t = np.linspace(0.0, 10.0, 200)
    loop = Rotation.from_axis_angle([0, 1, 0], -np.radians(130.0) * np.sin(np.pi * t / 10.0))
    return plot.euler(Rotation.from_axis_angle([0, 0, 1], np.radians(50.0) * t) * loop, "ZYX", t,
                      degrees=True, legend=False).ax.figure  # fmt: skip


def _reference_frame():
    r = Rotation.from_euler("ZYX", [[0, 0, 0], [30, 20, 10], [-60, 45, 90]], degrees=True)
    return plot.frame(r, [[0, 0, 0], [2, 0, 0], [0, 2, 1]], legend=False).ax.figure


REFERENCES = {"euler": _reference_euler, "frame": _reference_frame}


def _render(name: str, path: Path) -> None:
    fig = REFERENCES[name]()
    fig.set_size_inches(4, 3)
    for text in fig.findobj(matplotlib.text.Text):
        text.set_visible(False)
    fig.savefig(path, dpi=60)
    plt.close(fig)


def store_reference_images() -> None:
    plt.switch_backend("Agg")
    IMAGES.mkdir(exist_ok=True)
    for name in REFERENCES:
        _render(name, IMAGES / f"{name}.png")


@pytest.mark.parametrize("name", sorted(REFERENCES))
def test_picture_matches_the_stored_image(name, tmp_path):
    from matplotlib.testing.compare import compare_images

    _render(name, tmp_path / f"{name}.png")
    failed = compare_images(str(IMAGES / f"{name}.png"), str(tmp_path / f"{name}.png"), tol=2.0)
    assert failed is None, failed
