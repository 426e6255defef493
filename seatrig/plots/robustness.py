"""Figures of `seatrig robustness`: local sensitivities and the Monte Carlo spread under tolerances."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .canvas import _figure, _styled, _target, save


@_styled
def robustness_figures(summary: dict, folder, fmt: str = "png") -> list[Path]:
    """From `seatrig robustness`'s summary: (a) elasticities of TFE and travel to each design
    variable with their uncertainty, (b-c) Monte Carlo histograms of TFE and travel (mm) with
    the nominal value and the travel limit."""
    sens, mc = summary["sensitivities"], summary["monte_carlo"]
    label = (summary.get("model") or {}).get("criterion", "TFE")  # (the vertical seat's: SEAT/100)
    fig, axes = _figure((15.0, 4.8), 1, 3)
    names = list(sens["variables"])
    for k, (criterion, base) in enumerate((("tfe", sens["tfe"]), ("travel", sens["travel"]))):
        el = [sens["variables"][n][criterion] for n in names]
        values = [e["elasticity"] if e else np.nan for e in el]
        errors = [e["uncertainty"] * abs(sens["design"][n]) / base if e and base else 0.0 for e, n in zip(el, names)]
        axes[0].bar(np.arange(len(names)) + (k - 0.5) * 0.38, values, 0.38, yerr=errors, capsize=3,
                    label=label if criterion == "tfe" else "travel s_tx")
    axes[0].set_xticks(np.arange(len(names)), names)
    axes[0].axhline(0.0, color="k", lw=0.6)
    axes[0].set(ylabel="elasticity (x/f) df/dx (-)", title="(a) local sensitivities")
    axes[0].legend()
    values = [v for v in mc["values"] if v["tfe"] is not None]
    tfe = np.array([v["tfe"] for v in values])
    travel = np.array([v["travel"] for v in values]) * 1e3
    axes[1].hist(tfe, bins="auto", color="C0", alpha=0.8)
    axes[1].axvline(sens["tfe"], color="k", ls="--", label="design")
    axes[1].set(xlabel=f"{label} (-)", ylabel="samples", title=f"(b) {label} under tolerances ({len(values)} samples)")
    axes[2].hist(travel, bins="auto", color="C1", alpha=0.8)
    axes[2].axvline(sens["travel"] * 1e3, color="k", ls="--", label="design")
    if mc.get("travel_limit") is not None:
        p = mc["p_exceed"]
        axes[2].axvline(mc["travel_limit"] * 1e3, color="C3",
                        label=f"limit: P(exceed) = {p['estimate']:.3f} [{p['ci95'][0]:.3f}, {p['ci95'][1]:.3f}]")
    axes[2].set(xlabel="suspension travel s_tx (mm)", ylabel="samples", title="(c) travel under tolerances")
    for ax in axes[1:]:
        ax.legend()
    return [save(fig, _target(folder, "robustness", fmt))]
