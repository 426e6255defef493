"""Accuracy of the 1 ms MuJoCo scheme against an independent RK4 integration (tests/reference_model.py)
and against the same model at a 4x smaller step (docs/model.md §13): the README's "Accuracy" table
and docs/model.md §14's, which tests/test_doc_numbers.py holds to a run of `rows()`.

    python scripts/accuracy.py [DURATION_S]
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from reference_model import integrate, parameter_vector  # noqa: E402

import seatrig  # noqa: E402
from seatrig import criteria  # noqa: E402

DESIGNS = [{}, {"delta_f": 0.5}, {"delta_f": 0.2, "d_s": 1.4e-3, "d_o": 0.7e-3},
           {"delta_f": 0.3, "d_s": 1.6e-3, "d_o": 1.3e-3, "l_o": 25e-3},
           {"delta_f": 0.4, "d_s": 2.2e-3, "d_o": 0.7e-3, "l_o": 5e-3}]


def rows(duration: float = 60.0) -> list[dict]:
    """Per design: the reference's TFE and travel (m), and seatrig's deviations from it at 1 ms and
    0.25 ms and between the two steps (percent), on the default excitation of `duration` s."""
    noise = seatrig.excitation.band_limited_noise(duration=duration)
    out = []
    for design in DESIGNS:
        p = seatrig.Parameters.nominal().with_design(**design)
        acc, u = integrate(noise.x, noise.v, noise.a, noise.dt, 32, parameter_vector(p))
        ref, sref = criteria.transmissibility_factor(acc, noise.a, noise.sample_rate), float(u.max() - u.min())
        r1, r4 = seatrig.simulate(p, noise, 1e-3), seatrig.simulate(p, noise, 0.25e-3)
        pct = lambda a, b: 100 * (a / b - 1)  # noqa: E731
        out.append({"design": design, "name": ", ".join(f"{k}={v:g}" for k, v in design.items()) or "nominal",
                    "reference_tfe": ref, "reference_travel": sref,
                    "tfe_1ms": pct(r1.tfe, ref), "travel_1ms": pct(r1.travel, sref),
                    "tfe_025ms": pct(r4.tfe, ref), "travel_025ms": pct(r4.travel, sref),
                    "tfe_1_vs_025": pct(r1.tfe, r4.tfe), "travel_1_vs_025": pct(r1.travel, r4.travel)})
    return out


def main() -> None:
    print("| design | RK4 ref TFE | s_tx mm | 1 ms TFE | 1 ms s_tx | 0.25 ms TFE | 0.25 ms s_tx | 1 vs 0.25 ms TFE | s_tx |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows(float(sys.argv[1]) if len(sys.argv) > 1 else 60.0):
        cells = [f"{r[k]:+.2f} %" for k in ("tfe_1ms", "travel_1ms", "tfe_025ms", "travel_025ms",
                                             "tfe_1_vs_025", "travel_1_vs_025")]
        print(f"| {r['name']} | {r['reference_tfe']:.4f} | {r['reference_travel'] * 1e3:.2f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
