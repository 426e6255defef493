"""`seatrig explore`: the design studio in the browser (seatrig.explore)."""

from __future__ import annotations

from ..errors import SeatrigError
from .common import add_model_options, check_timestep, excitation_from, parameters_from, seat_model_from, whole_number
from .engine_options import add_engine_options, check_engine_options, engine_from

DEFAULT_PORT = 5006
_port = whole_number(0, "0 picks a free port")
BOKEH_MISSING = "seatrig explore needs Bokeh, which is not installed: pip install \"seatrig[explore]\""


def register(sub) -> None:
    p = sub.add_parser("explore", help="the design studio in the browser: live sliders, the front, pins, "
                                       "search and export",
                       description="Serve a page (a Bokeh server application, no network needed) where each "
                                   "slider change re-simulates the seat and shows TFE, travel, exposure and the "
                                   "engineering figures with transmissibility, PSDs, deflection and force "
                                   "characteristics; pin up to four designs to compare; run a search under a "
                                   "travel limit; download the design as a parameters file. The address carries "
                                   "the design (?d_s=...&d_o=...&l_o=...&delta_f=...; with --model vertical "
                                   "?spring_rate=...&d_o=...&delta_f=..., SEAT/100 for TFE). Stop with Ctrl-C.")
    p.add_argument("--study", metavar="DIR", help="a `seatrig pareto --out` folder: draw its front and list its "
                                                  "named points (selecting one loads its seat); a study of "
                                                  "the --model and --occupant given")
    add_model_options(p)
    add_engine_options(p)  # where the page's searches evaluate, as for optimize
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1, this machine only)")
    p.add_argument("--port", type=_port, default=DEFAULT_PORT,
                   help=f"port to serve on (default {DEFAULT_PORT}; 0: a free port)")
    p.add_argument("--no-browser", action="store_true", help="do not open the page in a browser")
    p.set_defaults(func=run)


def run(args) -> int:
    try:
        import bokeh  # noqa: F401 (optional: the explore extra)
    except ImportError:
        raise SeatrigError(BOKEH_MISSING) from None
    from ..explore.study import read_study
    check_timestep(args)
    check_engine_options(args)
    model = seat_model_from(args)
    study = read_study(args.study, model) if args.study else None
    parameters = parameters_from(args)
    excitation = excitation_from(args)
    from ..explore.app import ExploreSettings
    from ..explore.server import serve
    engines = []  # the searches' engine, started by the first search (a page may never search)

    def engine():
        if not engines:
            engines.append(engine_from(args))
        return engines[0]

    settings = ExploreSettings(parameters, excitation, args.timestep, study,
                               study.bounds if study is not None else model.bounds(), engine=engine, model=model)
    try:
        # the first view compiles the kernel and refuses a seat that cannot run, before any page opens
        serve(settings, args.host, args.port, browser=not args.no_browser,
              ready=lambda: settings.view(settings.opening()))
    finally:
        for started in engines:
            started.shutdown(wait=False, cancel_futures=True)
    return 0
