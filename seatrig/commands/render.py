"""`seatrig render`: an offscreen video of the simulated rig (one design, or two side by side)."""

from __future__ import annotations

from pathlib import Path

from .common import (add_model_options, add_quiet_option, check_timestep, excitation_from, finite_float,
                     parameters_from, quiet, seat_line)


def register(sub) -> None:
    from ..render import CAMERAS, FORMATS, VideoSettings
    d = VideoSettings()
    p = sub.add_parser(
        "render", help="render a video of the rig (MuJoCo offscreen, EGL) as MP4, GIF or PNG frames",
        description="Simulate the rig and render it offscreen with MuJoCo (MUJOCO_GL=egl unless you chose a "
                    "backend; Mesa's software EGL on a CPU machine, NVIDIA's EGL on a GPU machine). Frames are "
                    "drawn from the running simulation at the video rate. The overlay shows time, deflection and "
                    "the running W_d-weighted RMS of floor and seat; --magnify enlarges the drawn displacements "
                    "relative to the table (drawing only, physics untouched).")
    add_model_options(p, models=("horizontal",))
    p.add_argument("--out", required=True, metavar="FILE.mp4",
                   help="output: FILE.mp4 (H.264, yuv420p), FILE.gif, or a folder with --format png")
    p.add_argument("--format", choices=FORMATS, default=None,
                   help="mp4, gif or png (a folder of frame_NNNNN.png); default: from the --out suffix")
    p.add_argument("--start", type=finite_float, default=d.start, metavar="S",
                   help=f"simulated time of the first frame in s (default {d.start:g}); the simulation always runs from t = 0")
    p.add_argument("--duration", type=finite_float, default=None, metavar="S",
                   help="simulated span in s (default 10 s or the rest of the excitation)")
    p.add_argument("--fps", type=finite_float, default=d.fps, metavar="F", help=f"video frame rate (default {d.fps:g})")
    p.add_argument("--width", type=int, default=d.width, metavar="W",
                   help=f"frame width in pixels, both panels together with --compare (default {d.width}; even for MP4)")
    p.add_argument("--height", type=int, default=d.height, metavar="H", help=f"frame height in pixels (default {d.height})")
    p.add_argument("--camera", choices=CAMERAS, default=d.camera,
                   help=f"side (fixed), three_quarter (fixed) or follow (rides on the table); default {d.camera}")
    p.add_argument("--slowmo", type=finite_float, default=d.slowmo, metavar="K",
                   help=f"slow motion factor: the video lasts K x the simulated span (default {d.slowmo:g})")
    p.add_argument("--magnify", type=finite_float, default=d.magnify, metavar="K",
                   help=f"draw deflection and body motion relative to the table K times larger (default {d.magnify:g}; "
                        "1 = true scale); drawing only")
    p.add_argument("--no-shadows", action="store_true",
                   help="draw without shadows: about 2.5x faster on a CPU (Mesa software EGL)")
    p.add_argument("--compare", metavar="FOLDER", default=None,
                   help="render two designs side by side: the one given by --set (nominal by default) and the best "
                        "design of an optimisation or Pareto folder (its result.json, or the lowest-TFE point of "
                        "pareto.json; a path to either file also works)")
    p.add_argument("--no-progress", action="store_true", help="no progress on stderr (the same as --quiet)")
    add_quiet_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from .. import render
    check_timestep(args)
    parameters = parameters_from(args)
    settings = render.VideoSettings(start=args.start, duration=args.duration, fps=args.fps, width=args.width,
                                    height=args.height, camera=args.camera, slowmo=args.slowmo, magnify=args.magnify,
                                    shadows=not args.no_shadows)
    designs = [("" if not args.compare else parameters.seat_name, parameters)]
    print(seat_line(parameters, args))
    if args.compare:  # on the compared file's own seat where it records one, else on this one
        from ..results import best_seat
        compared, how = best_seat(args.compare, parameters)
        tfe = how.split(",")[0] if how.startswith("TFE") else ""
        designs.append((f"best of {Path(args.compare).name or args.compare} {tfe}".strip(), compared))
        print(f"compare with  {how}")
    # everything that can be checked before the (long) run is checked here: nothing is written on a bad input
    render.output_format(args.out, args.format)
    excitation = excitation_from(args)
    info = render.render_video(designs, excitation, settings, args.out, fmt=args.format, timestep=args.timestep,
                               progress=False if args.no_progress or quiet(args) else None)
    for note in excitation.source.get("notes", []):
        print(f"note: {note}")
    print(f"video         {info['out']} ({info['format']}, {info['frames']} frames, {info['width']}x{info['height']}, "
          f"{info['fps']:g} fps, {info['video_duration_s']:.2f} s)")
    print(f"simulated     {info['start_s']:g} to {info['start_s'] + info['simulated_s']:g} s, "
          f"drawing magnified x{settings.magnify:g}")
    for d in info["designs"]:
        label = d.pop("label")
        print(f"design        {label + ': ' if label else ''}{', '.join(f'{k}={v:.4g}' for k, v in d.items())}")
    print(f"rendering     {info['render_fps']:.1f} frames/s (OpenGL backend {info['backend']})")
    return 0
