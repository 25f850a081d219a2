"""brakelib.studies.contact: the bilateral model against a contact that can open."""
import numpy as np
import pytest

from brakelib.dynamics.system import Periods
from brakelib.model import equations, presets, stability
from brakelib.studies import contact


@pytest.fixture(scope="module")
def stable_brake():
    # below its Hopf point the equilibrium attracts: the pad stays pressed on, with the static load
    b = presets.real(c_a=360, c_b=1300)
    b = b.replace(mu_s=0.5 * stability.hopf_mu(b, friction_slope=True))
    assert np.all(stability.full_eigenvalues(b, friction_slope=True).real < 0)
    return b


def test_loads_of_a_pad_that_stays_on_are_the_static_load(stable_brake):
    L = contact.contact_loads(stable_brake, Periods(5000), Periods(50), n_out=2001)
    assert L.tensile_fraction == 0.0 and L.separated_fraction == 0.0
    assert L.min_contact_force == pytest.approx(equations.equilibrium(stable_brake).contact_force, rel=1e-6)
    assert L.preload == stable_brake.N


def test_loads_of_the_papers_real_brake_are_tensile_half_the_time():
    L = contact.contact_loads(presets.real(), Periods(300), Periods(100), n_out=4001)
    assert L.min_contact_force < -10 * L.preload
    assert 0.3 < L.tensile_fraction < 0.7 and 0.3 < L.separated_fraction < 0.7


def test_contacts_that_never_open_give_the_same_spectrum_bit_for_bit(stable_brake):
    (case,) = contact.compare_contacts(stable_brake, [1.0], Periods(50), Periods(300))
    for a, b in ((case.bilateral.spectrum, case.unilateral.spectrum), (case.bilateral.fine, case.unilateral.fine)):
        np.testing.assert_array_equal(a.exponents, b.exponents)
    assert case.bilateral.motion.kind == case.unilateral.motion.kind == "decaying"
    assert case.survives and case.bilateral.converged


@pytest.mark.parametrize("kw, match", [({"fine_factor": 1.0}, "fine_factor="), ({"fine_factor": float("nan")}, "fine_factor="),
                                       ({"scales": [0.0]}, "scales"), ({"scales": ["x"]}, "scales")])
def test_bad_arguments_are_named(stable_brake, kw, match):
    with pytest.raises(ValueError, match=match):
        contact.compare_contacts(stable_brake, **{"scales": [1.0], **kw})


def test_a_record_of_zero_length_is_refused(stable_brake):
    with pytest.raises(ValueError, match="t_record"):
        contact.contact_loads(stable_brake, Periods(10), Periods(0))
