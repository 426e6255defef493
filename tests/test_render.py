"""`seatrig render`: offscreen videos of the rig (MuJoCo + EGL, imageio-ffmpeg)."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import imageio.v3 as iio
import numpy as np
import pytest

from seatrig import iso2631, render
from seatrig.cli import main
from seatrig.excitation import sine
from seatrig.parameters import Parameters
from seatrig.simulation import simulate

# A 2 Hz, 20 mm floor sine: the nominal seat slips through its friction and deflects by
# about +/- 8 mm from the first period on (a noise record fades in over 2 s).
EXCITATION = sine(2.0, 0.02, 3.0)


@pytest.fixture(scope="module")
def excitation_csv(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("excitation") / "sine.csv"
    EXCITATION.to_csv(path)
    return path


def _magenta(frame: np.ndarray) -> np.ndarray:
    f = frame.astype(int)
    return (f[..., 0] > 180) & (f[..., 2] > 150) & (f[..., 1] < 90)


@pytest.mark.render
def test_mp4_has_duration_times_fps_frames_of_the_requested_size(tmp_path, excitation_csv):
    out = tmp_path / "rig.mp4"
    rc = main(["render", "--excitation", str(excitation_csv), "--duration", "2", "--fps", "10",
               "--width", "160", "--height", "120", "--camera", "follow", "--magnify", "20", "--out", str(out)])
    assert rc == 0
    frames = iio.imread(out, index=None)  # the same library reads it back
    assert frames.shape == (20, 120, 160, 3)
    meta = iio.immeta(out)
    assert meta.get("codec") == "h264"
    assert math.isclose(meta.get("fps"), 10.0)
    diffs = [np.abs(a.astype(int) - b.astype(int)).mean() for a, b in zip(frames[:-1], frames[1:])]
    assert min(diffs) > 0.05, "consecutive frames must differ"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["rig.mp4"], "no temporary file left"


@pytest.mark.render
def test_marker_moves_against_the_table_by_the_magnified_deflection():
    """In the camera riding on the table, the magenta marker on the seat frame moves by
    magnify x (simulated deflection), at the pixel scale of a pinhole camera."""
    magnify, width, height = 20.0, 320, 240
    settings = render.VideoSettings(duration=2.0, fps=10, width=width, height=height, camera="follow",
                                    magnify=magnify).checked(EXCITATION)
    panels: list = []
    columns, deflections = [], []
    for frame in render.render_frames([("", Parameters.nominal())], EXCITATION, settings,
                                      with_overlay=False, panels_out=panels):
        mask = _magenta(frame)
        assert mask.sum() >= 4, "the deflection marker must be visible"
        columns.append(np.argwhere(mask)[:, 1].mean())
        deflections.append(panels[0].last_state["u"])
    columns, deflections = np.array(columns), np.array(deflections)

    # the drawn state is the physics state: the same deflections as a plain simulation
    reference = simulate(Parameters.nominal(), EXCITATION)
    samples = settings.frame_samples(EXCITATION.sample_rate)
    np.testing.assert_allclose(deflections[1:], reference.u[samples[1:]], atol=1e-9)
    assert np.ptp(deflections) > 0.01  # the seat really slides (+/- ~8 mm)

    # expected pixel scale: focal length / depth of the marker along the camera's axis
    panel = panels[0]
    m, d = panel.draw_model, panel.draw_data
    cam = m.camera("follow").id
    marker = d.geom_xpos[m.geom(render.MARKER_GEOM).id]
    axis = -d.cam_xmat[cam].reshape(3, 3)[:, 2]
    depth = float(np.dot(marker - d.cam_xpos[cam], axis))
    focal = 0.5 * height / math.tan(math.radians(m.cam_fovy[cam]) / 2)
    expected_px_per_m = focal / depth * magnify

    slope, intercept = np.polyfit(deflections, columns, 1)
    residual = columns - (slope * deflections + intercept)
    assert slope == pytest.approx(expected_px_per_m, rel=0.03)
    assert np.abs(residual).max() < 1.0  # pixels
    assert np.ptp(columns) > 20  # visibly moving

    # and the projection helper agrees with the image for the last frame
    col, row = render.project(m, d, "follow", marker, width, height)
    assert col == pytest.approx(columns[-1], abs=1.0)


def test_running_weighted_rms_in_chunks_equals_the_whole_record():
    rng = np.random.default_rng(1)
    a = rng.standard_normal(5000)
    tracker = render.RunningWeightedRMS(1000.0)
    for chunk in np.array_split(a, [7, 500, 501, 3333]):
        tracker.update(chunk)
    assert tracker.value == pytest.approx(iso2631.weighted_rms(a, 1000.0, "Wd"), rel=1e-12)


def test_running_weighted_rms_below_1000_hz_is_the_oversampled_weighting_a_few_samples_late():
    rng = np.random.default_rng(2)
    a = rng.standard_normal(5000)
    tracker = render.RunningWeightedRMS(500.0)
    for chunk in np.array_split(a, [3, 7, 2000]):  # the first chunk shorter than the lag
        tracker.update(chunk)
    lag = iso2631.WeightingFilter("Wd", 500.0).delay
    assert lag > 0 and tracker.count == a.size - lag
    assert tracker.value == pytest.approx(iso2631.rms(iso2631.weighted(a, 500.0)[:a.size - lag]), rel=1e-12)


@pytest.mark.render
def test_gif_and_png_sequence(tmp_path, excitation_csv):
    common = ["render", "--excitation", str(excitation_csv), "--duration", "0.5", "--fps", "8",
              "--width", "64", "--height", "48", "--magnify", "5", "--no-shadows", "--camera", "three_quarter"]
    assert main([*common, "--out", str(tmp_path / "rig.gif")]) == 0
    gif = iio.imread(tmp_path / "rig.gif", index=None)
    assert gif.shape[:3] == (4, 48, 64)
    assert main([*common, "--format", "png", "--out", str(tmp_path / "frames")]) == 0
    names = sorted(p.name for p in (tmp_path / "frames").iterdir())
    assert names == [f"frame_{i:05d}.png" for i in range(4)]
    assert iio.imread(tmp_path / "frames" / names[0]).shape[:2] == (48, 64)
    # rendering again replaces the old sequence
    assert main([*common, "--duration", "0.25", "--format", "png", "--out", str(tmp_path / "frames")]) == 0
    assert len(list((tmp_path / "frames").iterdir())) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames", "rig.gif"]


@pytest.mark.render
def test_compare_puts_the_best_design_of_a_folder_beside_the_nominal(tmp_path, excitation_csv, capsys):
    folder = tmp_path / "pareto"
    folder.mkdir()
    nominal = Parameters.nominal().design
    soft = {**nominal, "d_s": 1.5e-3, "delta_f": 0.4}
    (folder / "pareto.json").write_text(json.dumps([
        {"design": {**nominal, "d_o": 0.8e-3}, "tfe": 1.02, "travel": 0.01},
        {"design": soft, "tfe": 0.91, "travel": 0.02},
        {"design": {**nominal, "d_s": 2.0e-3}, "tfe": float("nan")},
    ]))
    design, how = render.best_design(folder)
    assert design == pytest.approx(soft) and "TFE 0.910" in how
    out = tmp_path / "compare.mp4"
    assert main(["render", "--excitation", str(excitation_csv), "--duration", "1", "--fps", "5", "--width", "128",
                 "--height", "64", "--compare", str(folder), "--out", str(out)]) == 0
    frames = iio.imread(out, index=None)
    assert frames.shape == (5, 64, 128, 3)
    assert "d_s=0.0015" in capsys.readouterr().out
    (folder / "result.json").write_text(json.dumps({"design": {**nominal, "l_o": 0.02}, "tfe": 0.95}))
    assert render.best_design(folder)[0]["l_o"] == 0.02  # an optimisation result takes precedence
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"design": {"d_s": 1e-3}}))
    with pytest.raises(render.SeatrigError, match="lacks d_o"):
        render.best_design(bad)


@pytest.mark.parametrize("options, message", [
    (["--fps", "0"], "--fps 0"),
    (["--fps", "-5"], "--fps -5"),
    (["--width", "0"], "--width 0"),
    (["--height", "-120"], "--height -120"),
    (["--width", "161"], "must be even"),
    (["--start", "-1"], "outside the excitation"),
    (["--start", "5"], "outside the excitation"),
    (["--start", "2", "--duration", "2"], "outside the excitation"),
    (["--duration", "0"], "--duration 0"),
    (["--slowmo", "0"], "--slowmo 0"),
    (["--magnify", "-1"], "--magnify -1"),
    (["--compare", "/nonexistent/folder"], "no such folder"),
])
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, excitation_csv, capsys, options, message):
    out = tmp_path / "video" / "rig.mp4"
    rc = main(["render", "--excitation", str(excitation_csv), "--duration", "1", "--width", "160",
               "--height", "120", *options, "--out", str(out)])
    err = capsys.readouterr().err
    assert rc == 2
    assert message in err and err.count("\n") == 1
    assert not out.exists()
    assert not (tmp_path / "video").exists() or list((tmp_path / "video").iterdir()) == []


def test_unwritable_output_and_unknown_format(tmp_path, excitation_csv, capsys):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    rc = main(["render", "--excitation", str(excitation_csv), "--duration", "0.5", "--out", str(blocker / "rig.mp4")])
    assert rc == 2 and "cannot be written" in capsys.readouterr().err
    rc = main(["render", "--excitation", str(excitation_csv), "--duration", "0.5", "--out", str(tmp_path / "rig.avi")])
    assert rc == 2 and "cannot tell the video format" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a_file"]


@pytest.mark.subprocess
def test_no_offscreen_backend_names_the_backends_tried(tmp_path, excitation_csv):
    """With no usable EGL or OSMesa (here: PyOpenGL forced to another platform) the tool says
    which backends it tried and how to get one, exits 2 and writes nothing."""
    env = {k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "PYOPENGL_PLATFORM")}
    env["PYOPENGL_PLATFORM"] = "x11"
    out = tmp_path / "rig.mp4"
    proc = subprocess.run([sys.executable, "-m", "seatrig.cli", "render", "--excitation", str(excitation_csv),
                           "--duration", "0.5", "--out", str(out)], env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2, proc.stderr
    line = proc.stderr.strip()
    assert "\n" not in line
    assert "egl (" in line and "osmesa (" in line and "apt-get install" in line
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_progress_bar_reaches_the_total_and_off_a_terminal_writes_plain_lines():
    import io
    shown = io.StringIO()
    bar = render.Progress(7, stream=shown, enabled=True)
    for _ in range(7):
        bar.step()
    bar.finish()
    text = shown.getvalue()
    assert "7/7 frames" in text and "#" * 30 in text and text.endswith("\n")
    log = io.StringIO()  # StringIO is not a terminal: plain lines, the last state at the end
    bar = render.Progress(3, stream=log, label="render", clock=lambda: 0.0)
    for _ in range(3):
        bar.step()
    bar.finish()
    assert [line.split("frames")[0] for line in log.getvalue().splitlines()] == ["progress: render: 1/3 ",
                                                                                  "progress: render: 3/3 "]
    quiet = io.StringIO()
    bar = render.Progress(3, stream=quiet, quiet=True)
    bar.step()
    bar.finish()
    assert quiet.getvalue() == ""


def test_overlay_writes_text_only_in_its_box_at_the_top_right():
    # (at the top left it covered the occupant's head, which the cameras show left of centre)
    frame = np.full((90, 160, 3), 200, np.uint8)
    overlay = render.TextOverlay(90, 160)
    drawn = overlay.draw(frame, [("t 1.00 s", render.WHITE), ("u +1.00 mm", render.RED)])
    changed = np.argwhere(np.any(drawn != frame, axis=2))
    assert changed.size and changed[:, 0].max() < 45
    assert changed[:, 1].min() >= 160 * (1 - render.TextOverlay.WIDTH_FRACTION) and changed[:, 1].max() == 159
    assert np.array_equal(drawn[60:], frame[60:]) and np.array_equal(drawn[:, :70], frame[:, :70])
