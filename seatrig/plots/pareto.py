"""The Pareto study's figures (the paper's Fig. 4): the front, the characteristics and responses
of its first, middle and last named points beside the conventional seat, and the front's
hypervolume after n evaluations; of either seat model (`seatrig.plots.seats`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Sequence

import numpy as np

from ..errors import SeatrigError
from ..parameters import Parameters
from .canvas import _figure, _styled, _target, check_output, save
from .characteristics import configuration_axes
from .responses import _damper_axes, _deflection_axes, _elastic_axes, _spectrum_axes, _transmissibility_axes
from .seats import common_seat_figures

#: The fraction of the front panel's height kept free of data at its bottom, for the legend.
FRONT_LEGEND_BAND = 0.28


def selected_indices(count: int) -> list[int]:
    """0-based indices of the points 1, u/2 and u of u points (the paper shows 1, 5, 10)."""
    if count < 1:
        return []
    return sorted({0, max(0, math.ceil(count / 2) - 1), count - 1})


def pareto_points(pareto: dict) -> list[dict]:
    """The feasible points of a Pareto result dict, ordered stiff to soft (by travel limit)."""
    points = [pt for pt in pareto.get("points", []) if pt.get("feasible", True)]
    return sorted(points, key=lambda pt: (pt.get("travel_limit") or pt["travel"], pt["travel"]))


def _nominal(pareto: dict) -> dict | None:
    nominal = pareto.get("nominal")
    if nominal is None:
        for pt in pareto.get("points", []):
            if pt.get("nominal"):
                return pt["nominal"]
    return nominal


def pareto_figure_designs(pareto: dict, parameters: Parameters) -> list[tuple[str, Parameters]]:
    """(label, parameters) of the designs panels (b-f) of `pareto_figures` show, in this order:
    the first, middle and last named points of a Pareto result dict (labelled with the study's
    numbers, `point`, as in pareto.csv), and the conventional seat `parameters` unless its
    evaluation failed. The caller simulates each and passes the results to `pareto_figures`."""
    points = pareto_points(pareto)
    if not points:
        raise SeatrigError("the Pareto result has no feasible point to draw")
    designs = [(f"point {points[i].get('point', i + 1)}", parameters.with_design(**points[i]["design"]))
               for i in selected_indices(len(points))]
    nominal = _nominal(pareto)
    if nominal and nominal.get(_criterion(pareto)[0]) is not None:  # the conventional seat, in (a)'s colour C3
        designs.append((f"conventional ({parameters.seat_name})", parameters))
    return designs


def _criterion(pareto: dict) -> tuple[str, str]:
    """(record key, name) of the criterion the study minimised (--criterion tfe|vdv): the
    records' `tfe` is its model's criterion (TFE; SEAT/100 for the vertical seat)."""
    if pareto.get("criterion") == "vdv":
        return "vdv_ratio", "VDV ratio seat/floor"
    return "tfe", (pareto.get("model") or {}).get("criterion", "TFE")


@_styled
def pareto_figures(pareto: dict, parameters: Parameters, results: Sequence, folder, fmt: str = "png", *,
                   friction_loops) -> list[Path]:
    """The paper's Fig. 4 from a Pareto result dict (`ParetoResult.to_dict()`) and the
    simulations of its designs (`results`: the `SimulationResult`s of the designs of
    `pareto_figure_designs(pareto, parameters)`, in its order, and `friction_loops`: their
    `seatrig.lab.friction_loop`s; a figure never simulates).

    (a) the front, TFE (SEAT/100 for the vertical seat; or the VDV ratio for a `criterion`
    "vdv" study) vs travel, the nominal design marked and the first, middle and last kept points
    labelled with the study's numbers (`point`, as in pareto.csv); (b-d) spring, damper and
    friction characteristics of those three points and of the conventional seat (`parameters`,
    unless its evaluation failed); for the vertical seat (`friction_loops` None) (b) its
    preloaded spring with the buffers, (c) its mounted damper and (d) the deflections over a
    window of the record against ±q_C and ±q_T; (e-f) their seat-acceleration PSDs and
    transmissibilities (W_d; W_k for the vertical seat).
    Writes `pareto_front.<fmt>` and `pareto.<fmt>`, and `pareto_hypervolume.<fmt>` (the front's
    HV after n evaluations) when the study has one; returns the paths.
    """
    check_output(folder, fmt)
    designs = pareto_figure_designs(pareto, parameters)
    results = list(results)
    if len(results) != len(designs) or any(r.parameters != p for r, (_, p) in zip(results, designs)):
        raise SeatrigError(f"pareto_figures needs the simulations of the {len(designs)} designs of "
                           f"pareto_figure_designs ({', '.join(label for label, _ in designs)}), in that order")
    configs = [p for _, p in designs]
    labels = [label for label, _ in designs]
    vertical = common_seat_figures(results).name == "vertical"
    if (friction_loops is None) != vertical:
        raise SeatrigError("pareto_figures draws the friction loops of the horizontal seat's designs "
                           "(friction_loops), and none for the vertical seat (friction_loops=None)")
    friction_loops = None if vertical else list(friction_loops)
    if friction_loops is not None and len(friction_loops) != len(designs):
        raise SeatrigError(f"pareto_figures needs the friction loops of the {len(designs)} designs of "
                           f"pareto_figure_designs, {len(friction_loops)} given")
    points = pareto_points(pareto)
    chosen = [(i, points[i]) for i in selected_indices(len(points))]
    nominal = _nominal(pareto)
    written = []

    # the front is drawn in the criterion the study minimised (--criterion tfe|vdv)
    key, name = _criterion(pareto)

    def front(ax):
        archive = [r for r in pareto.get("front") or [] if r.get(key) is not None]
        if archive:  # every non-dominated evaluation of the study, as a staircase
            ax.step([r["travel"] * 1e3 for r in archive], [r[key] for r in archive], where="post", color="0.6",
                    lw=1.0, label=f"front ({len(archive)} non-dominated)")
        travel = np.array([pt["travel"] for pt in points]) * 1e3
        value = np.array([pt[key] for pt in points])
        ax.plot(travel, value, "o-", color="C0", label="named points (one per limit)")
        for i, pt in chosen:
            ax.annotate(str(pt.get("point", i + 1)), (pt["travel"] * 1e3, pt[key]), textcoords="offset points",
                        xytext=(6, 4))
        if nominal and nominal.get(key) is not None:  # a failed nominal evaluation has nothing to draw
            ax.plot([nominal["travel"] * 1e3], [nominal[key]], "s", color="C3", ms=8,
                    label=f"conventional: {parameters.seat_name}")
        ax.set(xlabel="suspension travel s_tx (mm)", ylabel=f"{name} (-)", title="(a) Pareto front")
        # A band kept empty below the data holds the legend: in any fixed corner, or where
        # matplotlib found room, it covered a point or the conventional seat on some fronts.
        lo, hi = ax.get_ylim()
        ax.set_ylim(lo - FRONT_LEGEND_BAND * (hi - lo) / (1 - FRONT_LEGEND_BAND), hi)
        ax.legend(loc="lower left", fontsize="small")

    fig, ax = _figure()
    front(ax)
    written.append(save(fig, _target(folder, "pareto_front", fmt)))

    fig, axes = _figure((15.0, 9.0), 2, 3)
    front(axes[0, 0])
    if vertical:
        _elastic_axes(axes[0, 1], results, labels)
        _damper_axes(axes[0, 2], results, labels)
        _deflection_axes(axes[1, 0], results)
        for ax in (axes[0, 1], axes[0, 2]):
            ax.legend(loc="best", fontsize="small")
    else:
        configuration_axes([axes[0, 1], axes[0, 2], axes[1, 0]], configs, labels, friction_loops)
    for ax, letter in zip((axes[0, 1], axes[0, 2], axes[1, 0]), "bcd"):
        ax.set_title(f"({letter}) {ax.get_title()}")
    _spectrum_axes(axes[1, 1], results, labels)
    axes[1, 1].set_title("(e) power spectral density")
    _transmissibility_axes(axes[1, 2], results, labels)
    axes[1, 2].set_title("(f) transmissibility")
    written.append(save(fig, _target(folder, "pareto", fmt)))
    if (pareto.get("hypervolume") or {}).get("attainment"):
        written.append(attainment_figure(pareto, _target(folder, "pareto_hypervolume", fmt)))
    return written


@_styled
def attainment_figure(pareto: dict, path) -> Path:
    """HV of the study's front after n evaluations (`hypervolume.attainment` of a Pareto
    result dict), with the final value marked: how quickly the search reached its front."""
    hv = pareto.get("hypervolume")
    if not hv or not hv.get("attainment"):
        raise SeatrigError("the Pareto result has no hypervolume (the nominal design failed: no reference point)")
    n = [a[0] for a in hv["attainment"]]
    value = [a[1] for a in hv["attainment"]]
    fig, ax = _figure()
    ax.plot(n, value, color="C0")
    ax.axhline(hv["value"], color="0.5", lw=0.8, ls="--", label=f"final HV {hv['value']:.4g} {hv['units']}")
    ref = hv["reference_point"]
    key, name = _criterion(pareto)
    name = "VDV ratio" if key == "vdv_ratio" else name
    ax.set(xlabel="evaluations", ylabel=f"hypervolume ({hv['units']})",
           title=f"front's HV after n evaluations (reference: travel {ref['travel'] * 1e3:.2f} mm, "
                 f"{name} {ref.get(key):.4f})")
    ax.legend(loc="lower right")
    return save(fig, path)
