"""The example scripts' runs for the docs' gallery (sphinx-gallery): the short arguments each
runs with (seconds each on two cores) and the figures they write to their output folder.

Every number and figure the gallery shows is the output of that run.
"""

import shutil
import tempfile
from pathlib import Path

from sphinx_gallery.scrapers import figure_rst

#: Where the examples write (a fresh folder per build).
RUNS = Path(tempfile.mkdtemp(prefix="seatrig-gallery-"))


def _floor_record() -> Path:
    """A floor acceleration record as a user would have one: 8 s at 500 Hz, columns t, a."""
    import seatrig

    path = RUNS / "floor.csv"
    if not path.exists():
        e = seatrig.excitation.band_limited_noise(duration=8.0, sample_rate=500.0)
        path.write_text("t,a\n" + "\n".join(f"{t:.4f},{a:.6g}" for t, a in zip(e.t, e.a)) + "\n")
    return path


def reset_argv(gallery_conf, script_vars) -> list[str]:
    """The command-line arguments of each example: an 8 s record instead of the default 60 s."""
    name = Path(script_vars["src_file"]).name
    return {
        "simulate_nominal.py": [str(RUNS / "nominal"), "8"],
        "sweep_design_variable.py": ["delta_f", "4", "8"],
        "run_measured_csv.py": [str(_floor_record()), "delta_f=0.5"],
    }.get(name, [])


def written_figures(block, block_vars, gallery_conf) -> str:
    """The PNG figures an example wrote into its folder `out` (seatrig's figures are drawn on
    their own canvases, not pyplot's, so the matplotlib scraper does not see them)."""
    out = block_vars["example_globals"].get("out")
    if not isinstance(out, Path) or not out.is_dir():
        return ""
    images = []
    for png, target in zip(sorted(out.glob("*.png")), block_vars["image_path_iterator"]):
        shutil.copyfile(png, target)
        images.append(target)
    return figure_rst(images, gallery_conf["src_dir"])
