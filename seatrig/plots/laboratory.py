"""Figures of the laboratory: the virtual lab's characterisation (the paper's Fig. 5) and the
identification of a suspension from measured records (`seatrig identify`)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .. import forces
from .canvas import LINE_STYLES, _figure, _styled, save
from .characteristics import damper_curve, spring_curve

#: Line styles of the force laws drawn beside the lab curves (black; one per design).
LAW_STYLES = ("-", "--")


@_styled
def lab_figure(lab_results: Sequence, path, labels: Sequence[str] | None = None) -> Path:
    """The paper's Fig. 5 from `seatrig.lab.LabResult`s: measured force-deflection of the
    suspension (a), force-velocity of the damper (b) and the friction loop (c), each beside
    the force law of the same design (thin black line)."""
    labels = list(labels) if labels is not None else [r.label for r in lab_results]
    fig, axes = _figure((15.0, 5.0), 1, 3)
    for i, (r, label) in enumerate(zip(lab_results, labels)):
        color, p = f"C{i}", r.parameters
        c = r.curves["force_deflection"]
        axes[0].plot(c["u"] * 1e3, c["force"], LINE_STYLES[i % 4], color=color, lw=1.0,
                     label=f"{label}: lab, k = {r.figures['spring_rate']:.0f} N/m")
        u, F = spring_curve(p)
        axes[0].plot(u * 1e3, F, color="k", ls=LAW_STYLES[i % 2], lw=0.7, label=f"{label}: spring law")
        for j, name in enumerate(r.damper_tests):
            c = r.curves[name]
            axes[1].plot(c["w"], c["force"], "o", ms=2.5, mew=0, alpha=0.6, color=color,
                         label=f"{label}: lab" if j == 0 else None)
        w_peak = max(np.max(np.abs(r.curves[n]["w"])) for n in r.damper_tests)
        w, F = damper_curve(p, np.linspace(-w_peak, w_peak, 400))
        # the law in black over the lab points: one colour for both hid the points under the line
        axes[1].plot(w, F, color="k", ls=LAW_STYLES[i % 2], lw=0.8, label=f"{label}: law")
        c = r.curves["friction"]
        axes[2].plot(c["u"] * 1e3, c["friction"], LINE_STYLES[i % 4], color=color,
                     label=f"{label}: sliding {r.figures['sliding_force']:.1f} N, breakaway "
                           f"{r.figures['breakaway_force']:.1f} N")
    axes[0].set(xlabel="deflection u (mm)", ylabel="suspension force (N)",
                title="(a) force-deflection, triangle 0.1 Hz")
    axes[1].set(xlabel="relative velocity w (m/s)", ylabel="damper force (N)",
                title="(b) damper force-velocity, sines")
    axes[2].set(xlabel="deflection u (mm)", ylabel="friction force (N)", title="(c) friction, triangle 1 Hz")
    for ax in axes:
        ax.legend()
    return save(fig, path)


@_styled
def identification_figure(fit, path) -> Path:
    """Measured against fitted, in the style of the paper's Fig. 5, from a
    `seatrig.identification.SuspensionFit`: (a) force-deflection of the spring records,
    (b) damper force-velocity of the damper records with the fitted law, (c) the friction
    loop of the friction records (force less the fitted spring, buffer and damper).
    """
    from ..identification.suspension import model_force

    fig, axes = _figure((15.0, 5.0), 1, 3)
    values = fit.values
    kinds = {"spring": axes[0], "damper": axes[1], "friction": axes[2]}
    drawn = {k: False for k in kinds}
    for i, r in enumerate(fit.records):
        ax, color, name = kinds[r.kind], f"C{i % 10}", Path(r.name).name
        model = model_force(r, values, fit.base)
        if r.kind == "spring":
            ax.plot(r.u * 1e3, r.F, ".", ms=1.0, color=color, alpha=0.5, label=f"{name}: measured")
            ax.plot(r.u_smooth * 1e3, model, "-", lw=0.9, color="k", label="fitted" if not drawn["spring"] else None)
        elif r.kind == "damper":
            ax.plot(r.w, r.F, ".", ms=1.5, color=color, alpha=0.6, label=f"{name}: measured")
        else:
            others = model_force(r, values, fit.base, parts=("spring", "buffer", "damper"))
            ax.plot(r.u * 1e3, r.F - others, ".", ms=1.5, color=color, alpha=0.6, label=f"{name}: measured")
            ax.plot(r.u_smooth * 1e3, model - others, "-", lw=0.9, color="k",
                    label="fitted" if not drawn["friction"] else None)
        drawn[r.kind] = True
    if drawn["damper"]:
        w_peak = max(float(np.max(np.abs(r.w))) for r in fit.records if r.kind == "damper")
        w = np.linspace(-w_peak, w_peak, 400)
        args = fit.base.damper_arguments(d_o=values["d_o"], l_o=values["l_o"])
        axes[1].plot(w, forces.evaluate(forces.damper_force, w, *args), "-", lw=0.9, color="k", label="fitted law")
    axes[0].set(xlabel="deflection u (mm)", ylabel="force (N)", title="(a) force-deflection")
    axes[1].set(xlabel="relative velocity w (m/s)", ylabel="damper force (N)", title="(b) damper force-velocity")
    axes[2].set(xlabel="deflection u (mm)", ylabel="friction force (N)", title="(c) friction loop")
    for kind, ax in kinds.items():
        if drawn[kind]:
            ax.legend(loc="best")
        else:
            ax.text(0.5, 0.5, f"no {kind} record", ha="center", va="center", transform=ax.transAxes)
    return save(fig, path)
