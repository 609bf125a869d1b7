"""One cable: the test vectors and identities of docs/physics.md §6, MoorPy, limits, derivatives."""


import numpy as np
import pytest

from explorer.physics import cable_state, catenary, catenary_from_length, straight
from explorer.physics.catenary import cable_kernel

W = 1.8424      # N/m, docs/physics.md §6 test vectors
L, Hh = 35.3553, 18.0


def test_vector_given_horizontal_tension():
    """docs/physics.md §6, row 'inextensible, given H'."""
    s = catenary(L, Hh, W, 800.0)
    assert s.slope_platform == pytest.approx(0.463704478, rel=1e-9)
    assert s.slope_exit == pytest.approx(0.555092903, rel=1e-9)
    assert s.unstretched_length == pytest.approx(39.6823385, rel=1e-9)


def test_vector_given_length():
    """docs/physics.md §6, row 'inextensible, given L0'."""
    s = catenary_from_length(L, Hh, W, 39.68233848707254)
    assert s.horizontal_tension == pytest.approx(800.0, rel=1e-9)
    assert s.vertical_platform == pytest.approx(370.963582, rel=1e-8)
    assert s.vertical_exit == pytest.approx(444.074323, rel=1e-8)


def test_vector_very_slack_u_shape():
    """docs/physics.md §6, row 'inextensible, very slack (U)': the low point is inside."""
    s = catenary_from_length(L, Hh, W, 50.0)
    assert s.horizontal_tension == pytest.approx(24.5804048, rel=1e-8)
    assert s.vertical_platform == pytest.approx(-26.9573167, rel=1e-8)
    assert s.vertical_exit == pytest.approx(65.1626833, rel=1e-8)
    assert s.tension_platform == pytest.approx(36.4814092, rel=1e-8)
    assert s.tension_exit == pytest.approx(69.6446092, rel=1e-8)
    # smallest tension along a U is H, and the lowest point lies below the platform end
    assert s.tension_lowest == pytest.approx(s.horizontal_tension)
    assert s.lowest_z < 0


def _random_cables(rng, n=2000):
    span = 10 ** rng.uniform(-2, 2.5, n)
    rise = rng.uniform(-1, 1, n) * 10 ** rng.uniform(-2, 2.5, n)
    w = 10 ** rng.uniform(-2, 1.5, n)
    chord = np.hypot(span, rise)
    # chord tensions from very slack (beta ~ 5) to very taut (beta ~ 1e-5)
    x = w * chord * 10 ** rng.uniform(-1, 5, n)
    return span, rise, w, x


def test_identities_on_random_cables():
    """V_B - V_A = w L0 and T_B - T_A = w h (docs/physics.md §2, §6), including U shapes and
    exits below the platform; the lowest tension is never above either end's."""
    span, rise, w, x = _random_cables(np.random.default_rng(1))
    s = cable_state(span, rise, w, x)
    scale = np.maximum(s.tension_exit, s.tension_platform)
    np.testing.assert_allclose(s.vertical_exit - s.vertical_platform,
                               w * s.unstretched_length, rtol=0, atol=1e-11 * scale.max())
    assert np.max(np.abs(s.tension_exit - s.tension_platform - w * rise) / scale) < 1e-12
    assert np.all(s.tension_lowest <= np.minimum(s.tension_platform, s.tension_exit) * (1 + 1e-12))
    assert np.all(s.unstretched_length >= np.hypot(span, rise) * (1 - 1e-12))
    assert np.all(s.lowest_z <= np.minimum(0, rise) + 1e-12)


def test_light_cable_equals_straight():
    """Rho -> 0: the catenary tends to the straight massless cable (docs/physics.md §2)."""
    span, rise, _, x = _random_cables(np.random.default_rng(2), 500)
    heavy = cable_state(span, rise, 1e-9, x)
    light = straight(span, rise, x)
    np.testing.assert_allclose(heavy.vertical_platform, light.vertical_platform, rtol=1e-6,
                               atol=1e-9 * x.max())
    np.testing.assert_allclose(heavy.unstretched_length, light.unstretched_length, rtol=1e-9)
    np.testing.assert_allclose(heavy.tension_exit, light.tension_exit, rtol=1e-6)


def test_small_sag_has_no_cancellation():
    """Taut level cable (h = 0, beta = w l / 2H down to 1e-9): the sag below the ends and the
    end slopes match the exact closed forms f = (2 H / w) sinh^2(beta / 2) and
    s_A = -sinh(beta) to 1e-12, where the textbook forms would lose every digit."""
    l, w = 50.0, 1.84
    H = np.array([1e2, 1e4, 1e6, 1e8, 1e10])
    beta = w * l / (2 * H)
    s = catenary(l, 0.0, w, H)
    np.testing.assert_allclose(-s.lowest_z, 2 * H / w * np.sinh(beta / 2) ** 2, rtol=1e-12)
    np.testing.assert_allclose(s.slope_platform, -np.sinh(beta), rtol=1e-12)
    np.testing.assert_allclose(s.vertical_exit - s.vertical_platform, w * s.unstretched_length,
                               rtol=1e-12)


def test_against_moorpy():
    """NREL MoorPy's catenary() (an independent implementation, test-only) on random cables
    given their unstretched length, with EA = 1e15 for an inextensible cable."""
    moorpy_catenary = pytest.importorskip("moorpy.Catenary").catenary
    rng = np.random.default_rng(3)
    for _ in range(40):
        l = rng.uniform(5, 150)
        h = rng.uniform(0.5, 40)
        w = rng.uniform(0.2, 5)
        L0 = np.hypot(l, h) * rng.uniform(1.0005, 1.3)
        fa_h, fa_v, fb_h, fb_v, _ = moorpy_catenary(l, h, L0, 1e15, w, CB=-1e6, Tol=1e-12)
        s = catenary_from_length(l, h, w, L0)
        # MoorPy's fAH/fAV are the forces on the lower end (A), fBV on the upper end
        assert s.horizontal_tension == pytest.approx(fa_h, rel=1e-6)
        assert s.vertical_platform == pytest.approx(fa_v, rel=1e-6, abs=1e-6 * fa_h)
        assert s.vertical_exit == pytest.approx(-fb_v, rel=1e-6)


def test_derivatives_against_finite_differences():
    """dV_A/dx and d2V_A/dx2 of the kernel against central differences (MoorPy's habit)."""
    span, rise, w, x = _random_cables(np.random.default_rng(4), 300)
    for l, h, wi, xi in zip(span, rise, w, x):
        r = cable_kernel(l, h, wi, xi)
        e = 1e-5 * xi
        rp = cable_kernel(l, h, wi, xi + e)
        rm = cable_kernel(l, h, wi, xi - e)
        assert r[8] == pytest.approx((rp[1] - rm[1]) / (2 * e), rel=1e-5, abs=1e-9)
        assert r[9] == pytest.approx((rp[8] - rm[8]) / (2 * e), rel=1e-4,
                                     abs=1e-7 * abs(r[8]) / xi)


def test_vertical_cable_is_the_limit_of_near_vertical_ones():
    """A cable right under its exit (l = 0) is an ordinary cable: finite, and the limit of
    l -> 0 at fixed chord tension (docs/physics.md §2), with T_B - T_A = w h."""
    for h in (18.0, -7.0):
        for x in (3.0, 50.0, 800.0):
            exact = cable_kernel(0.0, h, 1.84, x)
            near = cable_kernel(1e-9, h, 1.84, x)
            assert all(np.isfinite(exact))
            np.testing.assert_allclose(exact[1:8], near[1:8], rtol=1e-7, atol=1e-9)
            assert exact[4] - exact[3] == pytest.approx(1.84 * h)
            assert exact[0] == 0.0


def test_vertical_pull_shape():
    """The property the infeasibility certificate relies on (explorer.solvers.feasibility):
    for an exit above the platform V_A rises with the chord tension and is concave, then
    convex (one inflection at most); for an exit below it, V_A is concave."""
    rng = np.random.default_rng(5)
    for _ in range(300):
        l = 10 ** rng.uniform(-2, 2.5)
        h = rng.uniform(-1, 1) * 10 ** rng.uniform(-2, 2.5)
        w = 10 ** rng.uniform(-2, 1.5)
        c = np.hypot(l, h)
        xs = np.geomspace(0.02 * w * c, 1e6 * w * c, 1500)
        r = np.array([cable_kernel(l, h, w, x) for x in xs])
        sign = np.sign(r[:, 9])
        sign = sign[sign != 0]
        changes = np.count_nonzero(sign[1:] != sign[:-1])
        if h > 0:
            assert np.all(r[:, 8] > 0)
            assert changes <= 1 and sign[0] < 0
        else:
            assert changes == 0 and sign[0] < 0


def _random_elastic(rng, decade, stiff):
    """A random elastic cable: span and |rise| from 10^decade to 10^2.5 m (rise of either
    sign), w from 0.01 to 30 N/m, EA / (w c) from 10^stiff to 1e6; (l, h, w, c, EA)."""
    l = 10 ** rng.uniform(decade, 2.5)
    h = rng.uniform(-1, 1) * 10 ** rng.uniform(decade, 2.5)
    w = 10 ** rng.uniform(-2, 1.5)
    c = np.hypot(l, h)
    return l, h, w, c, w * c * 10 ** rng.uniform(stiff, 6)


def test_elastic_vertical_pull_shape():
    """The property the certificates rely on for elastic cables (explorer.solvers.feasibility,
    docs/physics.md §5), with ``elastic_pull``'s exact second derivative: for an exit above the
    platform the sign of V_A'' runs -, +, - in the chord tension (the stretch makes V_A concave
    again at high tension), any part possibly absent; for an exit below, V_A is concave. Values
    of V_A'' within ``elastic_pull``'s round-off estimate of zero (the certificates read them
    as concave) are not counted. Up to x = EA (100 % strain), on 300 random cables with
    EA / (w c) from 3 to 1e6."""
    from explorer.physics.elastic import elastic_pull

    rng = np.random.default_rng(8)
    humps = 0
    for _ in range(300):
        l, h, w, c, ea = _random_elastic(rng, -2.0, 0.5)
        xs = np.geomspace(0.2 * w * c, min(1e6 * w * c, ea), 1500)
        r = np.array([elastic_pull(l, h, w, ea, x) for x in xs])
        assert np.all(np.isfinite(r))
        d2 = np.where(np.abs(r[:, 2]) > r[:, 3], r[:, 2], 0.0)  # within e: sign unknown
        sign = np.sign(d2)
        sign = sign[sign != 0]
        runs = tuple(sign[np.r_[True, sign[1:] != sign[:-1]]])
        if h > 0:
            assert runs in ((-1,), (1,), (-1, 1), (1, -1), (-1, 1, -1)), (l, h, w, ea, runs)
            humps += 1 in runs
        else:
            assert runs == (-1,), (l, h, w, ea, runs)
    assert humps > 50


def test_elastic_pull_second_derivative():
    """``elastic_pull``'s V_A'' against central differences of the kernel's exact V_A' (the
    best of steps 1e-2 ... 1e-5 x; the kernel's V_A' carries round-off near 1e-12, so they
    agree to about 1e-4), and as EA grows (1e12 w c) against the inextensible cable's closed
    form (docs/physics.md §2) to 1e-6; its V_A, V_A' are the kernel's. 500 random elastic
    cables, slack to taut."""
    from explorer.physics.elastic import elastic_kernel, elastic_pull

    rng = np.random.default_rng(9)
    for _ in range(500):
        l, h, w, c, ea = _random_elastic(rng, -1.0, 1.0)
        x = w * c * 10 ** rng.uniform(-0.5, 3)
        v, dv, d2, _ = elastic_pull(l, h, w, ea, x)
        k = elastic_kernel(l, h, w, ea, x)
        assert (v, dv) == (k.V_A, k.dV)
        floor = 1e-9 * (abs(dv) + abs(h) / c) / x
        fd = [(elastic_kernel(l, h, w, ea, x * (1 + e)).dV
               - elastic_kernel(l, h, w, ea, x * (1 - e)).dV) / (2 * e * x)
              for e in (1e-2, 1e-3, 1e-4, 1e-5)]
        assert min(abs(d2 - f) for f in fd) <= 1e-3 * abs(d2) + floor, (l, h, w, ea, x)
        stiff = elastic_pull(l, h, w, 1e12 * w * c, x)[2]
        assert stiff == pytest.approx(cable_kernel(l, h, w, x).d2V, rel=1e-6, abs=floor)


def test_bad_parameters_raise():
    """A bad parameter raises ValueError naming it (STYLE.md)."""
    with pytest.raises(ValueError, match="weight_per_length"):
        catenary(10.0, 1.0, -1.0, 100.0)
    with pytest.raises(ValueError, match="horizontal_tension"):
        catenary(10.0, 1.0, 1.0, 0.0)
    with pytest.raises(ValueError, match="unstretched_length"):
        catenary_from_length(10.0, 0.0, 1.0, 9.0)


@pytest.mark.parametrize("l, h, L0, EA, expected", [
    (35.3553, 18, 39.70, 1e7, {"H": 443.372114, "V_A": 189.562649, "T_A": 482.195841,
                               "T_B": 515.357387}),
    (35.3553, 18, 39.60, 1e7, {"H": 16575.0476, "V_A": 8402.17719, "T_B": 18616.1258}),
    (0.01, 18, 18.5, 1e7, {"H": 1.0303e-3, "V_A": -0.46062769, "V_B": 33.6237723}),
    (100, 0, 100.5, 1e6, {"H": 506.709429, "V_A": -92.5806, "V_B": 92.5806}),
])
def test_elastic_vectors(l, h, L0, EA, expected):
    """docs/physics.md §6, the four elastic rows (taut, near-vertical slack, level; §3)."""
    from explorer.physics import elastic_catenary

    s = elastic_catenary(l, h, W, L0, EA)
    assert s.converged
    got = {"H": s.horizontal_tension, "V_A": s.vertical_platform, "V_B": s.vertical_exit,
           "T_A": s.tension_platform, "T_B": s.tension_exit}
    for key, value in expected.items():
        # the table's values carry 6-9 significant digits
        assert got[key] == pytest.approx(value, rel=5e-6, abs=1e-7), key
    assert s.stretched_length > L0


def test_elastic_against_moorpy():
    """MoorPy's catenary() with a finite EA, on random elastic cables (slack and taut)."""
    moorpy_catenary = pytest.importorskip("moorpy.Catenary").catenary
    from explorer.physics import elastic_catenary

    rng = np.random.default_rng(9)
    for _ in range(30):
        l = rng.uniform(5, 150)
        h = rng.uniform(0.5, 40)
        w = rng.uniform(0.2, 5)
        EA = 10 ** rng.uniform(5, 8)
        L0 = np.hypot(l, h) * rng.uniform(0.9995, 1.2)
        fa_h, fa_v, _, fb_v, _ = moorpy_catenary(l, h, L0, EA, w, CB=-1e6, Tol=1e-12)
        s = elastic_catenary(l, h, w, L0, EA)
        assert s.converged
        assert s.horizontal_tension == pytest.approx(fa_h, rel=1e-6)
        assert s.vertical_platform == pytest.approx(fa_v, rel=1e-6, abs=1e-6 * fa_h)
        assert s.vertical_exit == pytest.approx(-fb_v, rel=1e-6)


def test_elastic_tends_to_inextensible():
    """EA -> oo recovers the inextensible catenary of the same unstretched length."""
    from explorer.physics import elastic_catenary

    span, rise, w = np.array([35.3553, 80.0, 10.0]), np.array([18.0, 3.0, -4.0]), 1.8424
    L0 = np.hypot(span, rise) * 1.05
    stiff = elastic_catenary(span, rise, w, L0, 1e15)
    rigid = catenary_from_length(span, rise, w, L0)
    np.testing.assert_allclose(stiff.horizontal_tension, rigid.horizontal_tension, rtol=1e-7)
    np.testing.assert_allclose(stiff.vertical_platform, rigid.vertical_platform, rtol=1e-7,
                               atol=1e-7)
