"""The reference values of docs/theory.md section 7, through Python (the settings of tests/it/theory.rs and
tests/it/forces.rs: alpha = 0.8, T_0 = 1, the paper's `axis` geometry rule for the forces)."""

import math

import numpy as np

import grancasimir as gc

# docs/theory.md section 0: the reference values are reproduced "to about 1e-3 relative".
REFERENCE_RELATIVE = 1e-3


def test_density_structure_factor_at_phi_066_k_01():
    s = gc.structure(0.66, 0.8, np.array([0.1]))
    n = gc.StatePoint(0.66, 0.8).number_density
    assert math.isclose(n, 0.66 / math.pi, rel_tol=1e-15)
    assert math.isclose(s["s_nn"][0] / n, 0.088737, rel_tol=REFERENCE_RELATIVE)
    # The whole k = 0.1 row of the phi = 0.66 table (tests/it/theory.rs TABLE_066), normalised as there.
    t = gc.state(0.66, 0.8)["temperature"]
    expected = {"s_nt": -0.21006 * t, "s_tt": 0.89818 * t * t / n, "s_par": 2.1194 * t, "s_perp": 12.181 * t,
                "g": 3.1896 * t, "g_ex": 0.031974 * t}
    for key, value in expected.items():
        assert math.isclose(s[key][0], value, rel_tol=REFERENCE_RELATIVE), key


def test_reference_pair_force_at_phi_066_under_the_papers_rule():
    pair = gc.Configuration.reference_pair(200.0, 10.0, 30.0)
    result = gc.forces(pair, 0.66, 0.8, geometry="axis")
    assert result.names == ["A", "B"]
    assert math.isclose(result.pair_force, -0.0385, rel_tol=REFERENCE_RELATIVE)
    # A is pulled towards B (+x): attraction, F_AB < 0.
    assert math.isclose(result.forces[0, 0], 0.0385, rel_tol=REFERENCE_RELATIVE)
    assert abs(result.forces[0, 1]) < 1e-12
    assert gc.pair_force(pair, 0.66, 0.8, geometry="axis") == result.pair_force
    # The same through the reference configuration file (phi and alpha from the file).
    from_file = gc.Configuration.from_toml("data/configs/reference.toml")
    assert gc.pair_force(from_file, geometry="axis") == result.pair_force
    # The default (rotation-covariant) rule: README's table.
    assert math.isclose(gc.pair_force(pair, 0.66, 0.8), -0.01681, rel_tol=1e-3)


def test_sign_change_and_small_k_values():
    pair = gc.Configuration.reference_pair()
    phi_c = gc.sign_change_packing_fraction(pair, 0.8, geometry="axis", lower=0.3, upper=0.68)
    assert abs(phi_c - 0.551) <= 5e-4
    small_k = gc.Model(model="small-k", geometry="axis")
    assert math.isclose(gc.pair_force(pair, 0.66, 0.8, model=small_k), -0.03549, rel_tol=REFERENCE_RELATIVE)


def test_density_heat_flux():
    # docs/theory.md section 9.13: the reference pair at 0.66 with the dense driven set, without and with mu.
    driven = gc.Model(transport="garzo-chamorro-vega-reyes")
    coupled = gc.Model(transport="garzo-chamorro-vega-reyes", density_heat_flux=True)
    assert coupled.density_heat_flux and not driven.density_heat_flux
    assert "density_heat_flux=True" in repr(coupled)
    assert coupled.describe().endswith(" density_heat_flux=true")
    pair = gc.Configuration.reference_pair()
    assert math.isclose(gc.pair_force(pair, 0.66, 0.8, model=driven), 0.0403589, rel_tol=REFERENCE_RELATIVE)
    assert math.isclose(gc.pair_force(pair, 0.66, 0.8, model=coupled), 0.0451617, rel_tol=REFERENCE_RELATIVE)
    # mu = 0 for the elastic set: the switch changes nothing there.
    assert gc.pair_force(pair, 0.66, 0.8, model=gc.Model(density_heat_flux=True)) == gc.pair_force(pair, 0.66, 0.8)


def test_luding_equation_of_state():
    # docs/theory.md section 2.1: Luding's Z at phi = 0.659734 and the reference pair at 0.66 (tests/it/theory.rs).
    luding = gc.Model(eos="luding")
    assert luding.eos == "luding" and gc.Model().eos == "henderson"
    pair = gc.Configuration.reference_pair()
    assert math.isclose(gc.pair_force(pair, 0.66, 0.8, model=luding), -0.0057222, rel_tol=REFERENCE_RELATIVE)
    z = gc.state(0.659734, 0.8, model=luding)["compressibility_factor"]
    assert math.isclose(z, 8.88609, abs_tol=1e-5)
