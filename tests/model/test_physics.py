"""Formulas (1)-(3) against values computed by hand."""

import math

import pytest

from generator.model import physics


def test_resistance_unit_case():
    # l = 1 m, A = 1 m^2, mu = 1 Pa s -> R = 8 pi Pa s/m^3
    assert physics.resistance(1.0, 1.0, 1.0) == pytest.approx(8 * math.pi, rel=1e-15)


def test_resistance_scales_with_length_and_inverse_area_squared():
    # doubling l doubles R; doubling A quarters it
    base = physics.resistance(0.1, 2e-4, 0.0035)
    assert physics.resistance(0.2, 2e-4, 0.0035) == pytest.approx(2 * base)
    assert physics.resistance(0.1, 4e-4, 0.0035) == pytest.approx(base / 4)


def test_ascending_aorta_by_hand():
    # Table 1 row 1: A = 6.60507 cm^2, l = 5.5 cm, mu = 0.0035 Pa s
    # R = 8 * pi * 0.0035 * 0.055 / (6.60507e-4)^2 = 4.838053e-3 / 4.362695e-7 = 11 089.6 Pa s/m^3
    assert physics.resistance(0.055, 6.60507e-4, 0.0035) == pytest.approx(11089.6, rel=1e-5)
    # L = 9 * 1050 * 0.055 / (4 * 6.60507e-4) = 519.75 / 2.642028e-3 = 196 724 Pa s^2/m^3
    assert physics.inertance(0.055, 6.60507e-4, 1050) == pytest.approx(196724, rel=1e-5)
    # C = 3 pi * 0.055 * 0.01449987^3 / (2 * 0.4e6 * 0.00163)
    #   = 0.518363 * 3.048535e-6 / 1304 = 1.211848e-9 m^3/Pa
    assert physics.compliance(0.055, 0.01449987, 0.4e6, 0.00163) == pytest.approx(1.211848e-9, rel=1e-5)


@pytest.mark.parametrize("n", [1, 2, 7])
def test_split_keeps_totals(n):
    whole = physics.vessel_rlc(0.185, 3.59701e-4, 0.0107003, 0.00124, 0.4e6, 0.0035, 1050)
    part = whole.split(n)
    assert n * part.r_pa_s_per_m3 == pytest.approx(whole.r_pa_s_per_m3, rel=1e-14)
    assert n * part.l_pa_s2_per_m3 == pytest.approx(whole.l_pa_s2_per_m3, rel=1e-14)
    assert n * part.c_m3_per_pa == pytest.approx(whole.c_m3_per_pa, rel=1e-14)


def test_split_refuses_zero():
    with pytest.raises(ValueError, match="compartment count must be >= 1"):
        physics.RLC(1, 1, 1).split(0)


# --- Womersley's inertance and resistance (the physiological model) ------------------------------

def _bessel_by_series(n: int, z: complex, terms: int = 80) -> complex:
    """J_n(z) = sum_k (-1)^k (z/2)^(2k+n) / (k! (k+n)!): an implementation independent of SciPy."""
    return sum((-1) ** k * (z / 2) ** (2 * k + n) / (math.factorial(k) * math.factorial(k + n)) for k in range(terms))


def _womersley_by_series(alpha: float) -> complex:
    lam = alpha * complex(math.cos(0.75 * math.pi), math.sin(0.75 * math.pi))  # alpha i^(3/2)
    f10 = 2 * _bessel_by_series(1, lam) / (lam * _bessel_by_series(0, lam))
    return 1 / (1 - f10)


@pytest.mark.parametrize("alpha", [0.7, 2.4, 3.6, 7.0])
def test_womersley_factor_against_the_bessel_series(alpha):
    assert physics.womersley_impedance_factor(alpha) == pytest.approx(_womersley_by_series(alpha), rel=1e-10)


def test_womersley_factor_by_hand_at_3_6():
    # alpha 3.6 (Table 1's femoral at 1.2 Hz, issue 19): Re = 1.3016, -Im = 0.6924 (series above, 12 digits:
    # 1.30163951468, 0.692424340851)
    f = physics.womersley_impedance_factor(3.6)
    assert f.real == pytest.approx(1.30163951468, rel=1e-10)
    assert -f.imag == pytest.approx(0.692424340851, rel=1e-10)


def test_womersley_limits():
    # alpha -> 0: the parabolic profile's momentum 4/3 and Poiseuille's resistance, -Im = 8 / alpha^2
    small = physics.womersley_impedance_factor(0.01)
    assert small.real == pytest.approx(4 / 3, rel=1e-5)
    assert -small.imag * 0.01 ** 2 / 8 == pytest.approx(1.0, rel=1e-5)
    tiny = physics.womersley_impedance_factor(0.05)  # below SMALL_ALPHA: the limit itself
    assert tiny == complex(4 / 3, -8 / 0.05 ** 2)
    # the limit is continuous with the Bessel functions at the switch
    above = physics.SMALL_ALPHA * 1.000001
    assert physics.womersley_impedance_factor(above) == pytest.approx(complex(4 / 3, -8 / above ** 2), rel=1e-7)
    # alpha -> infinity: 1 + sqrt(2) / alpha, and R / R_Poiseuille = -Im alpha^2 / 8 -> alpha / (4 sqrt 2)
    # (+ 3/8, the next term of the asymptotic series)
    for alpha in (200.0, 2000.0):
        f = physics.womersley_impedance_factor(alpha)
        assert f.real == pytest.approx(1 + math.sqrt(2) / alpha, rel=1e-4)
        assert -f.imag * alpha ** 2 / 8 == pytest.approx(alpha / (4 * math.sqrt(2)) + 3 / 8, rel=1e-3)
    # no overflow far past where J0 of a complex argument does
    assert physics.womersley_impedance_factor(5000.0).real == pytest.approx(1 + math.sqrt(2) / 5000, rel=1e-6)
    # between the limits at every alpha, so formula (2)'s 9/4 is out of reach
    for alpha in (0.1, 1, 2, 5, 10, 20, 50):
        assert 1.0 < physics.womersley_impedance_factor(alpha).real < 4 / 3 + 1e-12
    with pytest.raises(ValueError, match="Womersley number must be a positive finite number"):
        physics.womersley_impedance_factor(0.0)


def test_womersley_inertance_of_the_ascending_aorta():
    # r = 1.45 cm at 1.2 Hz: alpha = 0.0145 sqrt(2 pi 1.2 1050 / 0.0035) = 21.8; L = rho l / A x 1.0646
    alpha = physics.womersley_number(0.0145, 2 * math.pi * 1.2, 1050, 0.0035)
    assert alpha == pytest.approx(0.0145 * math.sqrt(2 * math.pi * 1.2 * 1050 / 0.0035), rel=1e-12)
    assert alpha == pytest.approx(21.8, abs=0.05)
    area = math.pi * 0.0145 ** 2
    l_eff = physics.womersley_inertance(0.055, area, 0.0145, 1050, 0.0035, 2 * math.pi * 1.2)
    assert l_eff / (1050 * 0.055 / area) == pytest.approx(1.0646, abs=5e-4)


def test_viscous_ladder_is_womersley_at_the_heart_rate_and_poiseuille_at_dc():
    omega = 2 * math.pi * 1.219
    for radius in (0.0145, 0.0024, 0.001):
        area = math.pi * radius ** 2
        part = physics.vessel_rlc(0.1, area, radius, 0.001, 0.5e6, 0.0035, 1050, omega)
        r_x, l_x = physics.viscous_ladder(part, omega)

        def z(w):  # R + j w L_inf + R_x || j w L_x
            return part.r_pa_s_per_m3 + 1j * w * part.l_inf_pa_s2_per_m3 + r_x * 1j * w * l_x / (r_x + 1j * w * l_x)
        f = physics.womersley_impedance_factor(physics.womersley_number(radius, omega, 1050, 0.0035))
        womersley = 1j * omega * 1050 * 0.1 / area * f
        assert z(omega) == pytest.approx(womersley, rel=1e-10)
        assert z(1e-9).real == pytest.approx(part.r_pa_s_per_m3, rel=1e-9)  # DC: Poiseuille
        assert part.l_inf_pa_s2_per_m3 == pytest.approx(1050 * 0.1 / area, rel=1e-12)
        assert z(1e6).real == pytest.approx(part.r_pa_s_per_m3 + r_x, rel=1e-6)  # high frequency: + R_x


def test_kelvin_voigt_relaxation_time_by_hand():
    # Gamma = b1 / D + b0 = 0.0015 / 0.029 + 0.6 = 0.65172 kg/s; E h = 0.315e6 x 0.00163 = 513.45 N/m;
    # tau = 3 Gamma / (2 sqrt(pi) E h) = 1.95517 / 1820.17 = 1.0742e-3 s
    tau = physics.kelvin_voigt_relaxation_time(0.6, 0.0015, 0.029, 0.315e6, 0.00163)
    assert tau == pytest.approx(3 * (0.0015 / 0.029 + 0.6) / (2 * math.sqrt(math.pi) * 0.315e6 * 0.00163), rel=1e-12)
    assert tau == pytest.approx(1.0742e-3, rel=1e-4)
    # the same as Gamma C' / A^(3/2) with formula (3)'s C' for any radius
    for r in (0.005, 0.0145):
        c_per_m = physics.compliance(1.0, r, 0.315e6, 0.00163)
        assert (0.0015 / 0.029 + 0.6) * c_per_m / (math.pi * r ** 2) ** 1.5 == pytest.approx(tau, rel=1e-12)


def test_tapered_tube_resistance_is_the_cone_integral():
    # r(x) = r0 + (r1 - r0) x / l: integral of 8 mu / (pi r^4) = 8 mu l / (3 pi (r1 - r0)) (1/r0^3 - 1/r1^3)
    r0, r1, length, mu = 0.0045, 0.0033, 0.204, 0.0035
    exact = 8 * mu * length / (3 * math.pi * (r1 - r0)) * (1 / r0 ** 3 - 1 / r1 ** 3)
    whole = physics.tube_rlc(length, math.pi * r0 ** 2, r0, 0.0008, 0.8e6, mu, 1050, None, (r1 / r0) ** 2)
    assert whole.r_pa_s_per_m3 == pytest.approx(exact, rel=1e-9)
    # pieces add up to the whole
    halves = [physics.tube_rlc(length, math.pi * r0 ** 2, r0, 0.0008, 0.8e6, mu, 1050, None, (r1 / r0) ** 2, a, b)
              for a, b in ((0, 0.5), (0.5, 1))]
    assert sum(h.r_pa_s_per_m3 for h in halves) == pytest.approx(whole.r_pa_s_per_m3, rel=1e-9)
    assert sum(h.c_m3_per_pa for h in halves) == pytest.approx(whole.c_m3_per_pa, rel=1e-12)
    assert halves[1].r_pa_s_per_m3 > halves[0].r_pa_s_per_m3  # narrower downstream
