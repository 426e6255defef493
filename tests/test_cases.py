import math

import numpy as np
import pytest
from scipy import linalg

from seatrig import Parameters, SeatrigError
from seatrig import cases


# ISO 7096 (earth-moving machinery, operator seat vibration) tests with a light operator of
# 52-55 kg and a heavy one of 98-103 kg; seatrig's reference subject is taken as 75 kg.
ISO_7096_OPERATOR_MASS_KG = {"light": (52.0, 55.0), "heavy": (98.0, 103.0)}
REFERENCE_MASS_KG = 75.0


def body_matrices(p):
    """M, C, K of the body (q2, q3) on a seat frame held still, written from MODEL.md §2."""
    M = np.diag([p.m2, p.m3])
    K = np.array([[p.k12 + p.k2 + p.k23, -p.k23], [-p.k23, p.k23]])
    C = np.array([[p.c12 + p.c2 + p.c23, -p.c23], [-p.c23, p.c23]])
    return M, C, K


def body_modes(p):
    """Natural frequencies (Hz) and damping ratios of the body's two modes, from the
    eigenvalues lambda = -zeta omega +- i omega sqrt(1 - zeta^2) of the first-order system."""
    M, C, K = body_matrices(p)
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = linalg.eigvals(A)
    lam = lam[lam.imag > 0]  # one of each conjugate pair (both modes are underdamped)
    assert lam.size == 2
    order = np.argsort(np.abs(lam))
    return np.abs(lam[order]) / (2 * np.pi), -lam[order].real / np.abs(lam[order])


def normalised_apparent_mass(p, f):
    """Force the moving seat frame passes to the body per unit seat acceleration, divided by
    the body's static mass m2 + m3 (Fairley and Griffin's normalisation), at f (Hz)."""
    M, C, K = body_matrices(p)
    out = []
    for w in 2 * np.pi * np.atleast_1d(f):
        q1 = -1.0 / w ** 2  # unit seat acceleration
        drive = np.array([p.k12 + 1j * w * p.c12, 0.0]) * q1  # the seat frame pulls m2 through k12, c12
        q = np.linalg.solve(K + 1j * w * C - w ** 2 * M, drive)
        force = (p.k12 + 1j * w * p.c12) * (q1 - q[0])
        out.append(force / (p.m2 + p.m3))
    return np.array(out)


RATIOS = [53.5 / 75, 100.5 / 75, 0.3, 3.0]


@pytest.mark.parametrize("ratio", RATIOS)
def test_scaling_keeps_the_bodys_frequencies_damping_and_normalised_apparent_mass(ratio):
    p = Parameters.nominal()
    q = cases.scale_operator(p, ratio)
    f0, zeta0 = body_modes(p)
    f1, zeta1 = body_modes(q)
    np.testing.assert_allclose(f1, f0, rtol=1e-9)
    np.testing.assert_allclose(zeta1, zeta0, rtol=1e-9)
    # and each element on its own: sqrt(k / m) and c / (2 sqrt(k m))
    for k, c, m in (("k12", "c12", "m2"), ("k23", "c23", "m3"), ("k2", "c2", "m2")):
        kp, cp, mp = (getattr(p, n) for n in (k, c, m))
        kq, cq, mq = (getattr(q, n) for n in (k, c, m))
        assert math.sqrt(kq / mq) == pytest.approx(math.sqrt(kp / mp), rel=1e-12)
        assert cq / (2 * math.sqrt(kq * mq)) == pytest.approx(cp / (2 * math.sqrt(kp * mp)), rel=1e-12)
    f = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0])
    np.testing.assert_allclose(normalised_apparent_mass(q, f), normalised_apparent_mass(p, f), rtol=1e-9)
    # the body's static mass is the one scaled; the seat and its suspension are not the operator
    assert q.m2 + q.m3 == pytest.approx(ratio * (p.m2 + p.m3), rel=1e-12)
    body = {"m2", "m3", "k12", "k23", "k2", "c12", "c23", "c2"}
    assert {n: getattr(q, n) for n in Parameters.names() if n not in body} == \
           {n: getattr(p, n) for n in Parameters.names() if n not in body}


def test_the_apparent_mass_is_the_static_mass_at_low_frequency():
    """A check of the formula above that does not depend on seatrig: the body moves with the
    seat far below its resonances, so the normalised apparent mass tends to 1 (the hands'
    k2 to the inertial frame adds k2 / w^2 / (m2 + m3), small at 0.05 Hz)."""
    p = Parameters.nominal().replace(k2=0.0, c2=0.0)
    assert abs(normalised_apparent_mass(p, 0.05)[0]) == pytest.approx(1.0, rel=1e-3)


def test_builtin_cases_are_iso_7096_light_and_heavy_operators():
    p = Parameters.nominal()
    cs = {c.name: c for c in cases.builtin_cases(p, None)}
    assert set(cs) == {"paper", "light", "heavy"}
    assert cs["paper"].parameters == p
    for name, (low, high) in ISO_7096_OPERATOR_MASS_KG.items():
        q = cs[name].parameters
        operator_kg = REFERENCE_MASS_KG * (q.m2 + q.m3) / (p.m2 + p.m3)
        assert low <= operator_kg <= high, f"{name} operator of {operator_kg:.1f} kg is outside ISO 7096's {low}-{high} kg"
        assert body_modes(q)[0] == pytest.approx(body_modes(p)[0], rel=1e-9)


def test_a_valid_file(tmp_path):
    (tmp_path / "floor.csv").write_text("t,a\n" + "\n".join(f"{i / 100:.2f},{np.sin(i / 10):.6f}" for i in range(500)))
    (tmp_path / "cases.toml").write_text('''
version = 1
[[case]]
name = "paper"
[[case]]
name = "heavy on a loader"
operator = "heavy"
weight = 2.0
[case.excitation]
kind = "band_limited_noise"
duration = 8.0
rms_acceleration = 1.5
[[case]]
name = "measured"
mass_ratio = 0.8
[case.body]
k2 = 0.0
[case.excitation]
file = "floor.csv"
''')
    cs = cases.load_cases(tmp_path / "cases.toml")
    assert [c.name for c in cs] == ["paper", "heavy on a loader", "measured"]
    assert cs[1].weight == 2.0 and cs[1].excitation.duration == pytest.approx(8.0)
    assert cs[2].parameters.k2 == 0.0 and cs[2].parameters.m3 == pytest.approx(13.2 * 0.8)
    assert cs[2].excitation.sample_rate == 1000.0 and cs[0].excitation.duration == pytest.approx(60.0)


@pytest.mark.parametrize("text, message", [
    ("[[case]\nname='a'", "not valid TOML"),
    ("version = 2\n[[case]]\nname='a'", "version 2 is not supported"),
    ("cases = 1", "unknown top-level key 'cases'"),
    ("version = 1", "no [[case]] tables"),
    ("[[case]]\noperator='light'", "needs a name"),
    ("[[case]]\nname='a'\n[[case]]\nname='a'", "used twice"),
    ("[[case]]\nname='a'\ncolour='red'", "unknown key 'colour'"),
    ("[[case]]\nname='a'\noperator='giant'", "operator 'giant' is not one of"),
    ("[[case]]\nname='a'\noperator='light'\nmass_ratio=1.1", "not both"),
    ("[[case]]\nname='a'\nmass_ratio=9.0", "mass_ratio = 9.0"),
    ("[[case]]\nname='a'\n[case.body]\nd_s=1e-3", "not a body parameter"),
    ("[[case]]\nname='a'\n[case.body]\nm2=-3.0", "m2 = -3.0"),
    ("[[case]]\nname='a'\nweight=0", "weight = 0"),
    ("[[case]]\nname='a'\n[case.excitation]\nkind='sine'\nfile='x.csv'", "exactly one of file or kind"),
    ("[[case]]\nname='a'\n[case.excitation]\nkind='chirp'", "kind 'chirp' is not one of"),
    ("[[case]]\nname='a'\n[case.excitation]\nkind='sine'\nspeed=3", "excitation sine"),
    ("[[case]]\nname='a'\n[case.excitation]\nfile='missing.csv'", "does not exist"),
])
def test_malformed_files_are_refused_with_the_documented_errors(tmp_path, text, message):
    path = tmp_path / "cases.toml"
    path.write_text(text)
    with pytest.raises(SeatrigError, match=message.replace("[", "\\[").replace("(", "\\(")) as exc:
        cases.load_cases(path)
    assert "\n" not in str(exc.value)


def test_missing_and_binary_files(tmp_path):
    with pytest.raises(SeatrigError, match="does not exist"):
        cases.load_cases(tmp_path / "none.toml")
    (tmp_path / "b.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(SeatrigError, match="not UTF-8"):
        cases.load_cases(tmp_path / "b.toml")
    # a folder given as the file: one line naming it (it was an IsADirectoryError traceback)
    with pytest.raises(SeatrigError, match=r"cases file .* cannot be read: Is a directory"):
        cases.load_cases(tmp_path)
