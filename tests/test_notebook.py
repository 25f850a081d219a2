"""brakelib.notebook: papermill parameters are checked against the parameters cell."""
import pytest

from brakelib.book.notebook import assigned_names, check_parameters

OWN = "# Parameters of this page (papermill: -p NAME VALUE)\nmu_s = 0.85\nt_total, dt = 10.0, None\nx: int = 3\n"


def test_assigned_names():
    assert assigned_names(OWN) == ["mu_s", "t_total", "dt", "x"]


def test_known_injected_names_pass():
    assert check_parameters(["import x", OWN, "# Parameters\nmu_s = 0.9\n", "print(1)"]) == ["mu_s"]
    assert check_parameters([OWN]) == []


def test_typo_fails_naming_it_and_the_valid_names():
    with pytest.raises(ValueError, match=r"'mu_ss'.*parameters are: mu_s, t_total, dt, x"):
        check_parameters([OWN, "# Parameters\nmu_ss = 0.9\n"])


def test_no_history_checks_nothing():
    # nbval runs cells without storing history; papermill, which injects, stores it
    assert check_parameters([]) == []
    assert check_parameters(["print(1)"]) == []
