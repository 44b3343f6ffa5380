"""render and load_scene against `arealight render`'s OpenEXR output.

The reference image is written by the command-line tool (`arealight render
--layers`, a separate process) and read back with the OpenEXR package's own
reader, so the comparison goes through neither this module nor the
renderer's EXR writer on the Python side.
"""

import pathlib

import numpy as np
import OpenEXR
import pytest

import arealight
from conftest import ROOT, run

SCENES = ROOT / "scenes"
LAYERS = {"radiance": "", "diffuse": "diffuse.", "specular": "specular.", "emission": "emission."}


def read_exr(path: pathlib.Path) -> dict:
    """The four layers of an EXR from `arealight render --layers`, as (H, W, 3) float32."""
    with OpenEXR.File(str(path), separate_channels=True) as exr:
        channels = exr.channels()
        return {
            name: np.stack([channels[prefix + c].pixels for c in "RGB"], axis=-1)
            for name, prefix in LAYERS.items()
        }


def cli_render(cli, tmp_path, scene, *options) -> dict:
    out = tmp_path / "cli.exr"
    done = run(cli, "render", str(scene), "-o", str(out), "--layers", *options)
    assert done.returncode == 0, done.stdout + done.stderr
    return read_exr(out)


def assert_same_image(got: dict, expected: dict):
    assert set(got) == set(LAYERS)
    for name in LAYERS:
        assert got[name].dtype == np.float32, name
        assert got[name].shape == expected[name].shape, name
        np.testing.assert_array_equal(
            got[name].view(np.uint32), expected[name].view(np.uint32), err_msg=name
        )


@pytest.mark.parametrize(
    "scene,options,kwargs",
    [
        ("fig5a.toml", ["--width", "64", "--height", "48", "--spp", "4"], dict(width=64, height=48, spp=4)),
        ("fig8-n16.toml", ["--width", "40", "--spp", "1", "--method", "exact"], dict(width=40, spp=1, method="exact")),
        ("fig9.toml", ["--height", "30", "--tolerance", "1e-4"], dict(height=30, tolerance=1e-4)),
        ("fig6b.toml", ["--width", "32", "--height", "24", "--method", "mc:4:3"], dict(width=32, height=24, method="mc:4:3")),
    ],
)
def test_render_equals_cli_exr(cli, tmp_path, scene, options, kwargs):
    expected = cli_render(cli, tmp_path, SCENES / scene, *options)
    got = arealight.render(SCENES / scene, **kwargs)
    assert_same_image(got, expected)
    # Something is lit: the comparison is not between two black images.
    assert np.count_nonzero(got["diffuse"]) > 0


@pytest.mark.parametrize(
    "scene,options,kwargs",
    [
        # The scene's own `[render] shadows = "exact"`, then each mode given.
        ("room-shadows.toml", ["--width", "96", "--height", "72"], dict(width=96, height=72)),
        ("room-shadows.toml", ["--width", "64", "--shadows", "exact", "--method", "exact"], dict(width=64, shadows="exact", method="exact")),
        ("fig9-shadows.toml", ["--height", "30", "--shadows", "rays:4:7"], dict(height=30, shadows="rays:4:7")),
        ("room-shadows.toml", ["--width", "48", "--spp", "2", "--shadows", "ratio:3"], dict(width=48, spp=2, shadows="ratio:3")),
        ("room-shadows.toml", ["--width", "40", "--shadows", "none"], dict(width=40, shadows="none")),
        # A paper figure (`shadows = "none"` in its file) with shadows turned on.
        ("fig5a.toml", ["--width", "40", "--height", "30", "--shadows", "exact"], dict(width=40, height=30, shadows="exact")),
    ],
)
def test_render_with_shadows_equals_cli_exr(cli, tmp_path, scene, options, kwargs):
    expected = cli_render(cli, tmp_path, SCENES / scene, *options)
    got = arealight.render(SCENES / scene, **kwargs)
    assert_same_image(got, expected)
    assert np.count_nonzero(got["diffuse"]) > 0
    again = arealight.load_scene(SCENES / scene).render(**kwargs)
    assert_same_image(again, expected)


def test_shadows_darken_and_none_restores_the_unshadowed_image():
    scene = arealight.load_scene(SCENES / "room-shadows.toml")
    assert scene.shadows == "exact"
    assert arealight.load_scene(SCENES / "fig5a.toml").shadows == "none"
    shadowed = scene.render(width=64, height=48)
    free = scene.render(width=64, height=48, shadows="none")
    d_shadowed, d_free = shadowed["diffuse"], free["diffuse"]
    # Light is only taken away, and somewhere (the floor around the box
    # and teapot) a good deal of it.
    assert np.all(d_shadowed <= d_free * (1 + 1e-6) + 1e-12)
    assert np.count_nonzero(d_shadowed < 0.9 * d_free) > 20
    # The emission of lights seen directly does not depend on shadows.
    np.testing.assert_array_equal(shadowed["emission"], free["emission"])


def test_scene_object_path_and_text_render_alike(tmp_path):
    path = SCENES / "fig5b.toml"
    scene = arealight.load_scene(path)
    assert (scene.width, scene.height) == (1024, 768)
    assert scene.light_count >= 1 and scene.triangle_count > 0
    assert str(path) in repr(scene)
    first = scene.render(width=32, height=24)
    again = arealight.render(scene, width=32, height=24)
    from_path = arealight.render(str(path), width=32, height=24)
    from_text = arealight.render(path.read_text(), width=32, height=24)
    from_toml = arealight.Scene.from_toml(path.read_text(), base_dir=SCENES).render(width=32, height=24)
    for other in (again, from_path, from_text, from_toml):
        assert_same_image(other, first)


def test_width_alone_keeps_the_aspect_ratio():
    image = arealight.render(SCENES / "fig5b.toml", width=40)
    assert image["radiance"].shape == (30, 40, 3)
    image = arealight.render(SCENES / "fig5b.toml", height=15)
    assert image["radiance"].shape == (15, 20, 3)


def test_threads_do_not_change_the_image():
    one = arealight.render(SCENES / "fig5a.toml", width=48, height=36, threads=1)
    every = arealight.render(SCENES / "fig5a.toml", width=48, height=36, threads=0)
    assert_same_image(one, every)


def test_render_progress():
    calls = []
    arealight.render(SCENES / "fig5b.toml", width=64, height=100, progress=lambda d, t: calls.append((d, t)))
    assert calls and all(t == 100 for _, t in calls)
    assert calls[-1][0] == 100

    def stop(done, total):
        raise RuntimeError("stop rendering")

    with pytest.raises(RuntimeError, match="stop rendering"):
        arealight.render(SCENES / "fig5b.toml", width=16, height=12, progress=stop)


def test_missing_scene_is_file_not_found(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(FileNotFoundError) as error:
        arealight.load_scene(missing)
    assert str(missing) in str(error.value)
    with pytest.raises(FileNotFoundError):
        arealight.render(missing)


def test_malformed_scene_names_file_line_and_field(tmp_path):
    text = (SCENES / "fig5b.toml").read_text().replace("vertical_fov = 65.0", "vertical_fov = \"wide\"")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    line = next(i + 1 for i, l in enumerate(text.splitlines()) if "vertical_fov" in l)
    with pytest.raises(ValueError) as error:
        arealight.load_scene(bad)
    assert str(error.value).startswith(f"{bad}:{line}:"), str(error.value)
    assert "vertical_fov" in str(error.value)
    with pytest.raises(ValueError, match=r"^<string>:2:"):
        arealight.render("[camera]\nposition = 1\n")


def test_missing_geometry_file_is_an_os_error(tmp_path):
    text = (SCENES / "fig9.toml").read_text()
    moved = tmp_path / "fig9.toml"  # data/teapot.bpt is not beside it
    moved.write_text(text)
    with pytest.raises(OSError) as error:
        arealight.load_scene(moved)
    assert "teapot.bpt" in str(error.value)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(spp=0), "invalid setting `spp`: samples per pixel must be in 1..=4096, got 0"),
        (dict(width=0, height=10), "image size 0x10 has no pixels"),
        (dict(method="exact"), "material `floor`: exact mode needs an integer exponent"),
        (dict(method="exact", tolerance=1e-3), "tolerance applies to the chebyshev and auto methods only"),
        (dict(tolerance=-1.0), "tolerance must be in"),
        (dict(method="nope"), 'method: unknown method "nope"'),
    ],
)
def test_bad_render_settings(tmp_path, kwargs, message):
    scene = SCENES / "fig5a.toml"
    if kwargs.get("method") == "exact" and "tolerance" not in kwargs:
        text = scene.read_text().replace("exponent = 40.0", "exponent = 40.5")
        scene = tmp_path / "fractional.toml"
        scene.write_text(text)
    with pytest.raises(ValueError) as error:
        arealight.render(scene, **kwargs)
    assert str(error.value).startswith(message), str(error.value)


def test_scene_of_the_wrong_type():
    with pytest.raises(TypeError, match="scene: expected an arealight.Scene, a path or TOML text, got int"):
        arealight.render(3)
