"""Offscreen videos of the simulated rig (`seatrig render`).

The picture is drawn by MuJoCo's own renderer (`mujoco.Renderer`) from the running
simulation: a `Stepper` advances the physics between video frames and every frame is drawn
from its state, so nothing is simulated twice. Rendering needs an offscreen OpenGL context;
the tool uses EGL unless the user chose a backend with MUJOCO_GL: on a CPU-only machine EGL
is Mesa's software rasteriser (llvmpipe), on a GPU machine the NVIDIA driver's EGL, with no
change to the code. OSMesa is tried when EGL is missing (`offscreen_backend`). The choice is
handed to each renderer; MUJOCO_GL is never set for the process.

Drawing only (the physics is never touched):
- displacement magnification K (`magnify`): every body is drawn at floor + K (q - floor),
  i.e. the suspension deflection u and the body's motion relative to the table are drawn K
  times larger while the table itself moves by the true floor displacement; the buffer
  faces are drawn at u = +/- K q_C, and two red ticks beside the magenta deflection marker
  show the same limits;
- an overlay (Pillow, a matplotlib dependency) with time, deflection, buffer state and
  the running W_d-weighted RMS of floor and seat acceleration (ISO 2631-1, from t = 0).

The video is an H.264 MP4 (yuv420p, playable by ordinary players) written through
imageio-ffmpeg, which ships its own ffmpeg binary; a GIF (Pillow) or a PNG sequence on
request. Every output goes to a temporary name first (`seatrig.files`), so a failure never
leaves a half-written video.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import os
import re
import shutil
import tempfile
from pathlib import Path
from typing import Iterator, Sequence

import mujoco
import numpy as np

from . import files, iso2631, results
from .errors import SeatrigError, one_line
from .excitation import Excitation
from .parameters import Parameters
from .progress import Progress  # the frame counter
from .simulation import C_A1, DEFAULT_TIMESTEP_S, Stepper

#: Offscreen backends tried, in order, when the user did not choose one.
BACKENDS = ("egl", "osmesa")
BACKEND_HELP = ("install one: 'apt-get install libegl1 libgl1-mesa-dri' (EGL: NVIDIA driver or Mesa "
                "software) or 'apt-get install libosmesa6' (OSMesa, then MUJOCO_GL=osmesa)")
CAMERAS = ("side", "three_quarter", "follow")
FORMATS = ("mp4", "gif", "png")
#: Largest frame side (pixels): beyond 4K, H.264 levels and the offscreen buffer get unwieldy.
MAX_SIZE_PX = 4096
#: Smallest panel side (pixels) the renderer is asked for.
MIN_SIZE_PX = 16
PNG_FRAME = "frame_{:05d}.png"
_PNG_FRAME_RE = re.compile(r"frame_\d{5,}\.png")

# Names in the MJCF (models/seat_rig.xml).
MARKER_GEOM = "deflection_marker"
BUFFER_GEOMS = (("buffer_front", 1.0), ("buffer_rear", -1.0))

TICK_RGBA = np.array([0.85, 0.05, 0.05, 1.0], dtype=np.float32)


# --- settings -------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class VideoSettings:
    """What to render. Times in s of simulated time; sizes in pixels.

    duration: the simulated span; the video lasts duration * slowmo and has
    round(duration * fps * slowmo) frames. magnify: displacement magnification of the
    drawing (>= 1 makes mm-sized motions visible), the physics is unchanged.
    """

    start: float = 0.0
    duration: float | None = None  # None: 10 s or what is left of the excitation
    fps: float = 30.0
    width: int = 640
    height: int = 360
    camera: str = "side"
    slowmo: float = 1.0
    magnify: float = 10.0
    shadows: bool = True  # off: about 2.5x faster in Mesa's software rasteriser

    def checked(self, excitation: Excitation, panels: int = 1) -> "VideoSettings":
        """These settings with the duration filled in; SeatrigError if any is not allowed."""
        for name in ("start", "fps", "slowmo", "magnify"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise SeatrigError(f"--{name} {value!r} is not allowed: must be a finite number")
        if self.fps <= 0:
            raise SeatrigError(f"--fps {self.fps:g} is not allowed: must be > 0")
        if self.slowmo <= 0:
            raise SeatrigError(f"--slowmo {self.slowmo:g} is not allowed: must be > 0")
        if self.magnify <= 0:
            raise SeatrigError(f"--magnify {self.magnify:g} is not allowed: must be > 0")
        for name in ("width", "height"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or not 0 < value <= MAX_SIZE_PX:
                raise SeatrigError(f"--{name} {value!r} is not allowed: must be a whole number of pixels in 1..{MAX_SIZE_PX}")
        if self.width // panels < MIN_SIZE_PX or self.height < MIN_SIZE_PX:
            raise SeatrigError(f"frame {self.width}x{self.height} is too small: each of the {panels} panel(s) "
                               f"needs at least {MIN_SIZE_PX}x{MIN_SIZE_PX} pixels")
        if self.camera not in CAMERAS:
            raise SeatrigError(f"--camera {self.camera!r} is not allowed: use one of {', '.join(CAMERAS)}")
        span = excitation.duration
        if not 0 <= self.start < span:
            raise SeatrigError(f"--start {self.start:g} s lies outside the excitation (0 to {span:g} s)")
        duration = min(10.0, span - self.start) if self.duration is None else self.duration
        if not (math.isfinite(duration) and duration > 0):
            raise SeatrigError(f"--duration {duration!r} s is not allowed: must be > 0")
        if self.start + duration > span + 0.5 / excitation.sample_rate:
            raise SeatrigError(f"--start {self.start:g} s + --duration {duration:g} s lies outside the excitation "
                               f"(0 to {span:g} s)")
        if self.fps * self.slowmo > excitation.sample_rate:
            raise SeatrigError(f"--fps {self.fps:g} x --slowmo {self.slowmo:g} asks for more frames than simulation "
                               f"steps ({excitation.sample_rate:g} per s)")
        settings = dataclasses.replace(self, duration=float(duration))
        if settings.frame_count < 1:
            raise SeatrigError(f"--duration {duration:g} s at --fps {self.fps:g} gives no frame")
        return settings

    @property
    def frame_count(self) -> int:
        return int(round(self.duration * self.fps * self.slowmo))

    def frame_samples(self, sample_rate: float) -> np.ndarray:
        """Sample index (of the simulation) at which each frame is drawn."""
        times = self.start + np.arange(self.frame_count) / (self.fps * self.slowmo)
        return np.round(times * sample_rate).astype(np.int64)


def output_format(out: str | os.PathLike, requested: str | None = None) -> str:
    """'mp4', 'gif' or 'png' (a folder of frames): as asked, else from the file name."""
    if requested is not None:
        fmt = requested.lower().lstrip(".")
        if fmt not in FORMATS:
            raise SeatrigError(f"--format {requested!r} is not allowed: use one of {', '.join(FORMATS)}")
        return fmt
    suffix = Path(out).suffix.lower().lstrip(".")
    if suffix in ("mp4", "gif"):
        return suffix
    raise SeatrigError(f"cannot tell the video format of {str(out)!r}: name it .mp4 or .gif, "
                       "or give --format png for a folder of PNG frames")


def check_output(out: str | os.PathLike, fmt: str, width: int, height: int) -> Path:
    """Refuse an output that cannot be written, before any rendering is done."""
    out = Path(out)
    if fmt == "mp4" and (width % 2 or height % 2):
        raise SeatrigError(f"frame {width}x{height} is not allowed for H.264 MP4 (yuv420p): width and height must be even")
    if fmt == "png":
        if out.exists() and not out.is_dir():
            raise SeatrigError(f"--out {out} exists and is not a folder (a PNG sequence is written into a folder)")
        if out.is_dir():
            foreign = [p.name for p in out.iterdir() if not _PNG_FRAME_RE.fullmatch(p.name)]
            if foreign:
                raise SeatrigError(f"--out folder {out} holds other files ({foreign[0]}, ...): "
                                   "give a new or empty folder for the PNG frames")
        files.ensure_writable_folder(out.parent if str(out.parent) else Path("."))
    else:
        if out.is_dir():
            raise SeatrigError(f"--out {out} is a folder: give a file name ending in .{fmt}")
        files.ensure_writable_folder(out.parent if str(out.parent) else Path("."))
    return out


# --- the offscreen OpenGL backend -------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class GLBackend:
    """The offscreen OpenGL backend a `mujoco.Renderer` is built with.

    `name` is MUJOCO_GL's spelling (egl, osmesa, or the user's own choice); `context_class`
    is the GLContext class to use, or None for the one MuJoCo chose when it was imported.
    """
    name: str
    context_class: type | None = None


def _mujoco_gl_context_module():
    """The module whose `GLContext` mujoco.Renderer instantiates (MuJoCo >= 3.4 moved it)."""
    try:
        from mujoco.rendering.classic import gl_context
    except ImportError:
        from mujoco import gl_context
    return gl_context


def offscreen_backend() -> GLBackend:
    """The offscreen OpenGL backend to render with, checked by opening a small context.

    A MUJOCO_GL the user set wins: egl or osmesa is used and checked (no other is tried), any
    other value (glfw, glx with a display) is left to MuJoCo as it is. With MUJOCO_GL unset,
    EGL is tried, then OSMesa. MuJoCo picks its context class once, when it is first imported
    (and `import seatrig` imports it): with MUJOCO_GL unset it picks GLFW, which needs a
    display. So the class is chosen here, by name, and handed to the renderer (`renderer`);
    neither MUJOCO_GL nor MuJoCo's own choice is changed for the rest of the process.
    """
    chosen = os.environ.get("MUJOCO_GL", "").strip().lower()
    if chosen and chosen not in BACKENDS:
        return GLBackend(chosen)  # e.g. glfw with a display: the user's own choice, not second-guessed
    failures = []
    for name in (chosen,) if chosen else BACKENDS:
        try:
            module = __import__(f"mujoco.{name}", fromlist=["GLContext"])
            context = module.GLContext(MIN_SIZE_PX, MIN_SIZE_PX)
            context.make_current()
            context.free()
        except Exception as exc:  # noqa: BLE001 - any failure means: this backend is unusable here
            failures.append(f"{name} ({one_line(exc)})")
            continue
        return GLBackend(name, module.GLContext)
    if chosen:
        raise SeatrigError(f"no offscreen OpenGL context with MUJOCO_GL={chosen}: {failures[0]}; unset MUJOCO_GL "
                           f"to let seatrig try {' and '.join(BACKENDS)}, or {BACKEND_HELP}")
    raise SeatrigError(f"no offscreen OpenGL backend: tried {', '.join(failures)}; {BACKEND_HELP}")


def renderer(model: mujoco.MjModel, height: int, width: int, backend: GLBackend) -> mujoco.Renderer:
    """A `mujoco.Renderer` whose OpenGL context is of `backend`'s class.

    mujoco.Renderer takes no context argument: it instantiates its module's `GLContext` once,
    in its constructor, and keeps that context. The class is set for that one call only.
    """
    if backend.context_class is None:
        return mujoco.Renderer(model, height=height, width=width)
    module = _mujoco_gl_context_module()
    missing = object()
    mujoco_choice = getattr(module, "GLContext", missing)  # none at all with MUJOCO_GL=disable
    module.GLContext = backend.context_class
    try:
        return mujoco.Renderer(model, height=height, width=width)
    finally:
        if mujoco_choice is missing:
            del module.GLContext
        else:
            module.GLContext = mujoco_choice


# --- drawing ------------------------------------------------------------------------------

class RunningWeightedRMS:
    """The W_d-weighted RMS (m/s^2) of a signal from t = 0 up to now, updated in chunks, by the
    filter `iso2631.weighted` applies. Below 1000 Hz that filter oversamples and lags by a few
    samples (`iso2631.WeightingFilter.delay`): the RMS then covers t = 0 up to that lag ago."""

    def __init__(self, sample_rate: float, curve: str = "Wd"):
        self._filter = iso2631.WeightingFilter(curve, float(sample_rate))
        self._skip = self._filter.delay  # outputs from before t = 0, which `weighted` drops too
        self._sum_sq = 0.0
        self.count = 0

    def update(self, chunk: np.ndarray) -> float:
        if chunk.size:
            weighted = self._filter.process(chunk)
            drop = min(self._skip, weighted.size)
            weighted, self._skip = weighted[drop:], self._skip - drop
            self._sum_sq += float(np.dot(weighted, weighted))
            self.count += weighted.size
        return self.value

    @property
    def value(self) -> float:
        return math.sqrt(self._sum_sq / self.count) if self.count else 0.0


def drawing_model(model: mujoco.MjModel, parameters: Parameters, magnify: float, width: int, height: int) -> mujoco.MjModel:
    """A copy of the compiled scene for drawing: buffer faces at u = +/- magnify q_C, and an
    offscreen buffer of the frame's size. The physics model is not touched."""
    draw = copy.copy(model)  # a deep copy: MjModel owns its arrays
    for name, sign in BUFFER_GEOMS:
        gid = mujoco.mj_name2id(draw, mujoco.mjtObj.mjOBJ_GEOM, name)
        if gid >= 0:
            draw.geom_pos[gid, 0] += sign * (magnify - 1.0) * parameters.q_C
    # the offscreen buffer exactly the frame's size: a larger one costs time in a software rasteriser
    draw.vis.global_.offwidth, draw.vis.global_.offheight = int(width), int(height)
    return draw


def set_drawing_state(stepper: Stepper, draw: mujoco.MjData, draw_model: mujoco.MjModel, sample: int,
                      magnify: float) -> dict:
    """Pose the drawing data from the physics state at `sample`; return what the overlay shows.

    Positions are magnified about the table: drawn = floor + K (q - floor) for the seat frame
    and the backrest body; the head's slide (q3 - q2) is scaled by K, so the head is drawn
    at floor + K (q3 - floor) too.
    """
    rig, phys = stepper.rig, stepper.data
    floor = float(stepper.excitation.x[sample])
    q1 = float(phys.qpos[rig.seat_qpos])
    q2 = float(phys.qpos[rig.backrest_qpos])
    head_rel = float(phys.qpos[rig.head_qpos])
    draw.qpos[:] = phys.qpos
    draw.qpos[rig.seat_qpos] = floor + magnify * (q1 - floor)
    draw.qpos[rig.backrest_qpos] = floor + magnify * (q2 - floor)
    draw.qpos[rig.head_qpos] = magnify * head_rel
    draw.mocap_pos[:] = phys.mocap_pos
    draw.mocap_pos[rig.platform_mocap, 0] = floor
    mujoco.mj_fwdPosition(draw_model, draw)
    return {"floor": floor, "u": q1 - floor, "q1": q1, "q2": q2, "q3": q2 + head_rel}


def add_limit_ticks(scene: mujoco.MjvScene, draw_model: mujoco.MjModel, draw: mujoco.MjData,
                    parameters: Parameters, magnify: float, deflection: float) -> None:
    """Two red ticks beside the deflection marker, riding with the table, where the marker's
    edges are at u = +/- q_C (drawn magnified): when the marker meets a tick, the seat frame
    meets a buffer. `deflection` is the true u (m) of the state drawn."""
    gid = mujoco.mj_name2id(draw_model, mujoco.mjtObj.mjOBJ_GEOM, MARKER_GEOM)
    if gid < 0:
        return
    half = draw_model.geom_size[gid]
    rest_x = draw.geom_xpos[gid, 0] - magnify * deflection  # the marker's place at u = 0
    tick_half = np.array([0.15 * half[0] + 0.001, 0.2 * half[1], 1.2 * half[2]])
    y, z = draw.geom_xpos[gid, 1] - half[1], draw.geom_xpos[gid, 2] - 2.4 * half[2]
    for sign in (1.0, -1.0):
        if scene.ngeom >= scene.maxgeom:
            return
        pos = np.array([rest_x + sign * (magnify * parameters.q_C + half[0] + tick_half[0]), y, z])
        mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_BOX, tick_half, pos,
                            np.eye(3).ravel(), TICK_RGBA)
        scene.ngeom += 1


def project(model: mujoco.MjModel, data: mujoco.MjData, camera: str, point, width: int, height: int) -> np.ndarray:
    """Pixel (column, row) of a world point (m) in the image of a named camera (row 0 at the top)."""
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    if cid < 0:
        raise SeatrigError(f"the scene has no camera {camera!r}")
    rot = data.cam_xmat[cid].reshape(3, 3)  # columns: camera x (right), y (up), z (backwards)
    rel = rot.T @ (np.asarray(point, float) - data.cam_xpos[cid])
    focal = 0.5 * height / math.tan(math.radians(model.cam_fovy[cid]) / 2)
    return np.array([width / 2 + focal * rel[0] / -rel[2], height / 2 - focal * rel[1] / -rel[2]])


class TextOverlay:
    """Draws a few lines of text in a translucent box at the top right of an RGB frame."""

    #: The longest overlay line, in characters (the font is sized so that it fits the box).
    LINE_CHARS = 32
    #: The box takes at most this fraction of the frame's width, from the right: the cameras show
    #: the occupant's head left of centre, which a wider box covered (two panels side by side).
    WIDTH_FRACTION = 0.55

    def __init__(self, height: int, width: int | None = None):
        from PIL import ImageFont
        size = height / 26
        if width is not None:  # monospace: a character is about 0.6 of the font size wide
            size = min(size, self.WIDTH_FRACTION * width / (0.61 * self.LINE_CHARS))
        self.size = max(7, int(size))
        try:
            import matplotlib
            path = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSansMono.ttf"
            self.font = ImageFont.truetype(str(path), self.size)
        except (ImportError, OSError):
            self.font = ImageFont.load_default()

    def draw(self, frame: np.ndarray, lines: Sequence[tuple[str, tuple[int, int, int]]]) -> np.ndarray:
        """The frame with the lines written in; only the box's pixels are composited."""
        from PIL import Image, ImageDraw
        pad, step = max(2, self.size // 3), int(self.size * 1.25)
        measure = ImageDraw.Draw(Image.new("L", (1, 1)))
        box_w = int(max((measure.textlength(text, font=self.font) for text, _ in lines), default=0)) + 2 * pad
        box_w, box_h = min(box_w, frame.shape[1]), min(2 * pad + step * len(lines), frame.shape[0])
        # top right: the cameras frame the rig left of centre, with the occupant's head near the
        # top (a box at the top left covered it)
        x0 = frame.shape[1] - box_w
        region = Image.fromarray(np.ascontiguousarray(frame[:box_h, x0:])).convert("RGBA")
        layer = Image.new("RGBA", region.size, (0, 0, 0, 140))
        pen = ImageDraw.Draw(layer)
        for i, (text, colour) in enumerate(lines):
            pen.text((pad, pad + i * step), text, font=self.font, fill=(*colour, 255))
        out = frame.copy()
        out[:box_h, x0:] = np.asarray(Image.alpha_composite(region, layer).convert("RGB"))
        return out


WHITE, RED, YELLOW = (255, 255, 255), (255, 90, 90), (255, 220, 80)


class Panel:
    """One design on screen: its simulation, its drawing copy of the scene and its renderer."""

    def __init__(self, label: str, parameters: Parameters, excitation: Excitation, settings: VideoSettings,
                 width: int, timestep: float = DEFAULT_TIMESTEP_S, backend: GLBackend | None = None):
        self.label, self.parameters, self.settings = label, parameters, settings
        backend = backend or offscreen_backend()
        self.width, self.height = width, settings.height
        self.stepper = Stepper(parameters, excitation, timestep, scene=True)
        self.sample_rate = self.stepper.excitation.sample_rate
        self.draw_model = drawing_model(self.stepper.model, parameters, settings.magnify, width, settings.height)
        self.draw_data = mujoco.MjData(self.draw_model)
        try:
            self.renderer = renderer(self.draw_model, settings.height, width, backend)
        except Exception as exc:  # noqa: BLE001 - e.g. MUJOCO_GL=glfw without a display
            raise SeatrigError(f"cannot create an offscreen OpenGL context with MUJOCO_GL={backend.name} "
                               f"({one_line(exc)}); unset MUJOCO_GL to let seatrig try egl and osmesa, "
                               f"or {BACKEND_HELP}") from None
        self.floor_rms = RunningWeightedRMS(self.sample_rate)
        self.seat_rms = RunningWeightedRMS(self.sample_rate)
        self.overlay = TextOverlay(settings.height, width)
        self.last_state: dict = {}

    def close(self) -> None:
        self.renderer.close()

    def frame(self, sample: int, with_overlay: bool = True) -> np.ndarray:
        """Advance the simulation to `sample` (never backwards) and draw it."""
        st = self.stepper
        before = st.position
        if sample > before:
            st.advance(sample - before)
            self.floor_rms.update(st.excitation.a[before:sample])
            self.seat_rms.update(st.out[C_A1, before:sample])
        state = set_drawing_state(st, self.draw_data, self.draw_model, sample, self.settings.magnify)
        state.update(t=sample / self.sample_rate, floor_rms=self.floor_rms.value, seat_rms=self.seat_rms.value)
        self.last_state = state
        self.renderer.update_scene(self.draw_data, camera=self.settings.camera)
        self.renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = bool(self.settings.shadows)
        add_limit_ticks(self.renderer.scene, self.draw_model, self.draw_data, self.parameters, self.settings.magnify,
                        state["u"])
        rgb = self.renderer.render()
        return self.overlay.draw(rgb, self.overlay_lines(state)) if with_overlay else rgb

    def overlay_lines(self, s: dict) -> list[tuple[str, tuple[int, int, int]]]:
        q_c = self.parameters.q_C
        hit = abs(s["u"]) > q_c
        ratio = s["seat_rms"] / s["floor_rms"] if s["floor_rms"] > 0 else float("nan")
        slow = f"  slow x{self.settings.slowmo:g}" if self.settings.slowmo != 1 else ""
        limit = TextOverlay.LINE_CHARS
        label = self.label if len(self.label) <= limit else self.label[:limit - 1] + "…"
        lines = [(label, YELLOW)] if label else []
        lines += [
            (f"t {s['t']:6.2f} s{slow}  drawn x{self.settings.magnify:g}", WHITE),
            (f"u {s['u'] * 1e3:+6.2f} mm  stops ±{q_c * 1e3:.2f}{' HIT' if hit else ''}", RED if hit else WHITE),
            (f"a_w m/s2 floor {s['floor_rms']:.3f} seat {s['seat_rms']:.3f}", WHITE),
            (f"seat/floor {ratio:.3f} (W_d, from 0 s)", WHITE),
        ]
        return lines


def render_frames(designs: Sequence[tuple[str, Parameters]], excitation: Excitation, settings: VideoSettings,
                  timestep: float = DEFAULT_TIMESTEP_S, with_overlay: bool = True,
                  panels_out: list | None = None, backend: GLBackend | None = None) -> Iterator[np.ndarray]:
    """Yield the RGB frames (uint8, height x width x 3) of the designs side by side.

    The settings must already be checked (`VideoSettings.checked`). `panels_out`, if given,
    receives the Panel objects (their `last_state` describes the frame just yielded);
    `backend` is the OpenGL backend to draw with (default: `offscreen_backend()`).
    """
    backend = backend or offscreen_backend()
    widths = [settings.width // len(designs)] * len(designs)
    widths[-1] = settings.width - sum(widths[:-1])
    panels = []
    try:
        for (label, parameters), width in zip(designs, widths):
            panels.append(Panel(label, parameters, excitation, settings, width, timestep, backend))
        if panels_out is not None:
            panels_out.extend(panels)
        for sample in settings.frame_samples(panels[0].sample_rate):
            parts = [panel.frame(int(sample), with_overlay) for panel in panels]
            yield parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)
    finally:
        for panel in panels:
            panel.close()


# --- writing ------------------------------------------------------------------------------

def write_frames(frames: Iterator[np.ndarray], out: str | os.PathLike, fmt: str, fps: float,
                 progress: Progress | None = None) -> int:
    """Write the frames as `fmt` to `out`, atomically; return the number of frames."""
    out = Path(out)
    count = 0
    if fmt == "png":
        return _write_png_sequence(frames, out, progress)
    import imageio.v2 as imageio
    with files.atomic_path(out) as tmp:
        if fmt == "mp4":
            writer = imageio.get_writer(tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264",
                                        pixelformat="yuv420p", macro_block_size=1, quality=None,
                                        ffmpeg_log_level="error",
                                        ffmpeg_params=["-crf", "20", "-preset", "medium", "-movflags", "+faststart"])
            try:
                for frame in frames:
                    writer.append_data(frame)
                    count += 1
                    if progress:
                        progress.step()
            finally:
                writer.close()
        else:  # gif: Pillow writes it in one go (frames held in memory; GIFs are short)
            collected = []
            for frame in frames:
                collected.append(frame)
                count += 1
                if progress:
                    progress.step()
            import imageio.v3 as iio
            iio.imwrite(tmp, np.stack(collected), extension=".gif", duration=1000.0 / fps, loop=0)
    return count


def _write_png_sequence(frames: Iterator[np.ndarray], out: Path, progress: Progress | None) -> int:
    """Frames into a temporary folder beside `out`, each written atomically, then the folder
    is put in place of `out` (an old sequence there is replaced only once the new one is complete)."""
    import imageio.v3 as iio
    parent = out.parent if str(out.parent) else Path(".")
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=parent))
    except OSError as exc:
        raise SeatrigError(f"cannot write {out}: {exc.strerror or exc}") from None
    count = 0
    try:
        for frame in frames:
            files.write_bytes(staging / PNG_FRAME.format(count), iio.imwrite("<bytes>", frame, extension=".png"))
            count += 1
            if progress:
                progress.step()
        old = None
        if out.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=parent))
            os.replace(out, old / "sequence")
        os.replace(staging, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except OSError as exc:
        raise SeatrigError(f"cannot write {out}: {exc.strerror or exc}") from None
    finally:
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
    return count


def render_video(designs: Sequence[tuple[str, Parameters]], excitation: Excitation, settings: VideoSettings,
                 out: str | os.PathLike, fmt: str | None = None, timestep: float = DEFAULT_TIMESTEP_S,
                 progress: bool | None = None) -> dict:
    """Render and write a video of one or two designs; return what was written.

    Every input is checked before rendering starts (SeatrigError, nothing written).
    """
    if not 1 <= len(designs) <= 2:
        raise SeatrigError(f"{len(designs)} designs given: a video shows one, or two side by side")
    fmt = output_format(out, fmt)
    settings = settings.checked(excitation, panels=len(designs))
    backend = offscreen_backend()
    check_output(out, fmt, settings.width, settings.height)
    bar = Progress(settings.frame_count, enabled=progress, label="render", unit="frames")
    panels: list[Panel] = []
    frames = render_frames(designs, excitation, settings, timestep, panels_out=panels, backend=backend)
    try:
        count = write_frames(frames, out, fmt, settings.fps, bar)
    finally:
        frames.close()
        bar.finish()
    return {"out": str(out), "format": fmt, "frames": count, "width": settings.width, "height": settings.height,
            "fps": settings.fps, "video_duration_s": count / settings.fps, "simulated_s": settings.duration,
            "start_s": settings.start, "backend": backend.name, "render_fps": bar.rate,
            "designs": [{"label": label, **p.design} for label, p in designs]}


# --- the design to compare with -------------------------------------------------------------

best_design = results.best_design  # render --compare's source of the second design
