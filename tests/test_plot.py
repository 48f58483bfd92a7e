"""orientation.plot: the example scripts render, and what is drawn is the mathematics.

The drawn data are read back from the artists and checked against independent
computations: scipy for Euler interpolation and rigid transforms, closed forms for the
wrap times, the gimbal-lock distance and the stereographic projection's inverse.
"""

from __future__ import annotations

import subprocess
import sys

import matplotlib
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.colors import to_rgb
from scipy.spatial.transform import RigidTransform as SciRigidTransform
from scipy.spatial.transform import Rotation as SciRotation

from orientation import Rotation
from orientation import plot

from .conftest import EPS64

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
