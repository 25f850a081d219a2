"""Continuation against exact answers: the Hopf normal form (Hopf point and first
Lyapunov coefficient in closed form), the Bautin normal form's fold of cycles, the
brake's Hopf point against the eigenvalue crossing, its period doublings against the
brute-force section and the Floquet exponent through zero, the CLI."""
import json
import math
import shutil

import numpy as np
import pytest

from brakelib.cli import main
from brakelib.dynamics import continuation as C
from brakelib.dynamics import orbits as O
from brakelib.dynamics.systems import bautin_system, stuart_landau_system
from brakelib.model.equations import linearise
from brakelib.model.presets import fundamental


def test_stuart_landau_hopf_point_and_first_lyapunov_coefficient():
    for a, w in ((-1.0, 2.0), (0.5, 3.0)):
        s = stuart_landau_system(mu=-0.5, omega=w, a=a, b=0.3)
        br = C.continue_equilibria(s, 0, (-0.5, 0.5))
        hb = [p for p in br.special if p.type == "HB"]
        assert len(hb) == 1
        assert abs(hb[0].value) < 1e-6 and hb[0].accuracy < 1e-6
        assert hb[0].omega == pytest.approx(w, rel=1e-9)
        # l1 = 2 a / omega with <q, q> = 1 (see systems.stuart_landau_rhs)
        assert hb[0].lyapunov_coefficient == pytest.approx(2 * a / w, rel=1e-6)
        assert br.stop == "end of range"
        # stability changes at the Hopf point
        assert br.points[0].stable and not br.points[-1].stable


def test_stuart_landau_branch_from_hopf_follows_the_closed_form_radius():
    s = stuart_landau_system(mu=-0.5, omega=2.0, a=-1.0, b=0.5)
    br = C.continue_equilibria(s, 0, (-0.5, 0.5))
    o, lam = C.hopf_orbit(s, 0, br.special[0], "y", lam_range=(-0.5, 0.5))
    assert lam > 0  # supercritical: the cycle exists where the equilibrium is unstable
    pb = C.continue_orbits(s, 0, (-0.5, 0.5), o, lam)
    for p in pb.points[::5]:
        r = math.sqrt(p.value)
        assert p.state[0] == pytest.approx(r, rel=1e-6)
        assert p.period == pytest.approx(2 * math.pi / (2.0 + 0.5 * r * r), rel=1e-8)
        assert p.stable
    assert not [sp for sp in pb.special if sp.type in ("LPC", "PD", "NS")]


def test_bautin_fold_of_cycles_located_exactly():
    beta = 1.0
    s = bautin_system(mu=0.2, beta=beta, omega=1.0)
    eq = C.continue_equilibria(s, 0, (0.2, -0.5))
    hb = [p for p in eq.special if p.type == "HB"][0]
    assert hb.lyapunov_coefficient > 0  # subcritical
    assert hb.lyapunov_coefficient == pytest.approx(2 * beta / 1.0, rel=1e-5)
    r2 = (beta + math.sqrt(beta ** 2 + 4 * 0.2)) / 2
    o = O.periodic_orbit(s, [1.2, 0.0], "y", 0.0, 1)
    assert o.points[0, 0] == pytest.approx(math.sqrt(r2), rel=1e-8)
    br = C.continue_orbits(s, 0, (-0.5, 0.2), o, 0.2, direction=-1)
    lpc = [p for p in br.special if p.type == "LPC"]
    assert len(lpc) == 1
    assert lpc[0].value == pytest.approx(-beta ** 2 / 4, abs=1e-6)
    assert lpc[0].accuracy < 1e-6
    assert lpc[0].state[0] == pytest.approx(math.sqrt(beta / 2), abs=1e-3)
    # stable outer cycle before the fold, unstable inner one after it
    assert br.points[0].stable and not br.points[-1].stable


def test_brake_hopf_point_equals_the_eigenvalue_crossing():
    from scipy.optimize import brentq

    base = fundamental()
    br = C.continue_equilibria(base, "mu_s", (0.3, 0.9))
    hb = [p for p in br.special if p.type == "HB"]
    assert len(hb) == 1

    def growth(m):
        return np.linalg.eigvals(linearise(base.replace(mu_s=m)).A).real.max()

    ref = brentq(growth, 0.3, 0.9, xtol=1e-13)
    assert hb[0].value == pytest.approx(ref, abs=1e-8)
    assert hb[0].lyapunov_coefficient < 0  # supercritical
    # the coefficient does not depend on the difference step
    l1b = C.first_lyapunov_coefficient(C.family(base, "mu_s").at(hb[0].value), hb[0].state, h=1e-3)
    assert l1b == pytest.approx(hb[0].lyapunov_coefficient, rel=1e-4)


@pytest.fixture(scope="module")
def cascade():
    from brakelib.model.equations import simulate

    base = fundamental()
    y = simulate(base.replace(mu_s=0.8), 200.0, n_out=10).y[-1]
    for mu in (0.76, 0.72, 0.68):
        y = simulate(base.replace(mu_s=mu), 100.0, n_out=10, y0=y).y[-1]
    o = O.orbit_from_simulation(base.replace(mu_s=0.66).as_system(), "v_a", 0.0, 1, t_transient=200.0,
                                n_points=64, y0=y)
    brs, pds = C.period_doubling_cascade(base, "mu_s", (0.3, 0.9), o, 0.66, max_doublings=1)
    return base, o, brs, pds


def test_period_doublings_agree_with_the_brute_force_section(cascade):
    from brakelib.dynamics.bifurcation import estimate_period
    from brakelib.dynamics.poincare import poincare_section

    base, o, brs, pds = cascade
    assert len(pds) == 2
    p1, p2 = pds[0].value, pds[1].value
    assert p1 < p2 and pds[0].crossings == 1 and pds[1].crossings == 2
    assert pds[0].accuracy < 1e-6 and pds[1].accuracy < 1e-6
    # the doubled orbit at the midpoint, simulated: 2 crossings of v_a = 0 per period,
    # i.e. twice the period below the first doubling
    mid = 0.5 * (p1 + p2)
    b2 = brs[1]
    k = int(np.argmin(np.abs(b2.values - mid)))
    sec = poincare_section(base.replace(mu_s=float(b2.values[k])).as_system(), "v_a", 0.0, 1, t_transient=200.0,
                           n_points=64, y0=b2.points[k].state, rtol=1e-10, atol=1e-13)
    assert estimate_period(sec.points, 2) == 2
    j = int(np.argmin(np.abs(brs[0].values - (p1 - 0.02))))
    below = poincare_section(base.replace(mu_s=float(brs[0].values[j])).as_system(), "v_a", 0.0, 1,
                             t_transient=200.0, n_points=64, y0=brs[0].points[j].state, rtol=1e-10, atol=1e-13)
    assert estimate_period(below.points, 2) == 1


def test_largest_floquet_exponent_crosses_zero_at_the_period_doubling(cascade):
    base, o, brs, pds = cascade
    br = brs[0]
    lam1 = np.array([np.log(np.abs(p.multipliers[0])) / p.period for p in br.points])
    v = br.values
    before = lam1[v < pds[0].value - 1e-4]
    after = lam1[v > pds[0].value + 1e-4]
    assert before.size and after.size
    assert before[-1] < 0 < after[0]
    # the critical multiplier is -1 at the located point
    assert np.min(np.abs(pds[0].orbit.multipliers + 1.0)) < 1e-5


def test_feigenbaum_ratios_formula():
    p = [1.0, 2.0, 2.25, 2.3125]
    assert C.feigenbaum_ratios(p) == pytest.approx([4.0, 4.0])


AUTO_DIR = "/usr/lib/auto-07p"

_AUTO_F90 = """
SUBROUTINE FUNC(NDIM,U,ICP,PAR,IJAC,F,DFDU,DFDP)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM, ICP(*), IJAC
  DOUBLE PRECISION, INTENT(IN) :: U(NDIM), PAR(*)
  DOUBLE PRECISION, INTENT(OUT) :: F(NDIM)
  DOUBLE PRECISION, INTENT(INOUT) :: DFDU(NDIM,NDIM), DFDP(NDIM,*)
{consts}
  DOUBLE PRECISION ZETA, FN, XMU, FF
  ZETA = Z0 + DA*CT*U(3)/VV
  FN = KH*(U(1)*ST - U(2))
  XMU = PAR(1)*TANH(AL*ZETA)*(MUK + (1.0D0-MUK)/COSH(BE*ZETA))
  FF = DA*XMU*(NN + FN)
  F(1) = U(3)
  F(2) = U(4)
  F(3) = (-CA*U(3) - KA*U(1) - FN*ST - FF*CT)/MA
  F(4) = (-CB*U(4) - KB*U(2) + FN)/MB
END SUBROUTINE FUNC

SUBROUTINE STPNT(NDIM,U,PAR,T)
  IMPLICIT NONE
  INTEGER, INTENT(IN) :: NDIM
  DOUBLE PRECISION, INTENT(INOUT) :: U(NDIM),PAR(*)
  DOUBLE PRECISION, INTENT(IN) :: T
  PAR(1) = {mu0}
  U(1) = {y1}
  U(2) = {y2}
  U(3) = 0.0D0
  U(4) = 0.0D0
END SUBROUTINE STPNT

SUBROUTINE BCND
END SUBROUTINE BCND
SUBROUTINE ICND
END SUBROUTINE ICND
SUBROUTINE FOPT
END SUBROUTINE FOPT
SUBROUTINE PVLS
END SUBROUTINE PVLS
"""

_AUTO_C = """NDIM=   4, IPS =   1, IRS =   0, ILP =   1
ICP =  [1]
NTST=  60, NCOL=   4, IAD =   3, ISP =   1, ISW = 1, IPLT= 0, NBC= 0, NINT= 0
NMX=  400, NPR=  1000, MXBF=  10, IID =   2, ITMX= 8, ITNW= 7, NWTN= 3, JAC= 0
EPSL= 1e-08, EPSU = 1e-08, EPSS =1e-06
DS  =   0.002, DSMIN=  1e-06, DSMAX=   0.01, IADS=   1
NPAR = 1, THL =  {}, THU =  {}
UZSTOP = {1: [0.29, 0.9]}
"""

_AUTO_RUN = """import sys
sys.path.insert(0, "%s/python")
import auto
r = auto.run(e="brake", c="brake")
hb = r("HB")[0]
print("RESULT HB", repr(hb["PAR(1)"]))
p = auto.run(hb, IPS=2, ICP=[1, 11], NTST=200, NCOL=4, NMX=800, DS=0.001, DSMAX=0.005, ISP=2,
             UZSTOP={1: [0.3, 0.75]})
print("RESULT PD", repr(p("PD")[0]["PAR(1)"]))
""" % AUTO_DIR


def _fortran(v: float) -> str:
    return ("%.17e" % float(v)).replace("e", "D")


def test_auto07p_cross_check(tmp_path):
    """The fundamental model's Hopf point and first period doubling against AUTO-07p
    (collocation, an independent method), where the Debian package auto-07p and a
    Fortran compiler are installed (apt-get install auto-07p gfortran)."""
    import os
    import subprocess

    from brakelib.model.equations import equilibrium, pack

    if not os.path.isdir(os.path.join(AUTO_DIR, "python", "auto")):
        pytest.skip("AUTO-07p is not installed (Debian/Ubuntu: apt-get install auto-07p gfortran)")
    if shutil.which("gfortran") is None:
        pytest.skip("AUTO-07p needs gfortran to compile the equations file (apt-get install gfortran)")
    b = fundamental(mu_s=0.3)
    names = ["MA", "MB", "KA", "KB", "CA", "CB", "KH", "ST", "CT", "DA", None, "MUK", "AL", "BE", "NN", "VV", "Z0"]
    consts = "\n".join(f"  DOUBLE PRECISION, PARAMETER :: {nm}={_fortran(v)}" for nm, v in zip(names, pack(b)) if nm)
    y = equilibrium(b).y
    (tmp_path / "brake.f90").write_text(_AUTO_F90.format(consts=consts, mu0=_fortran(0.3), y1=_fortran(y[0]),
                                                         y2=_fortran(y[1])))
    (tmp_path / "c.brake").write_text(_AUTO_C)
    (tmp_path / "run.py").write_text(_AUTO_RUN)
    out = subprocess.run(["python3", "run.py"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    vals = dict(line.split()[1:] for line in out.stdout.splitlines() if line.startswith("RESULT"))
    assert "HB" in vals and "PD" in vals, out.stdout[-2000:] + out.stderr[-2000:]
    eq = C.continue_equilibria(fundamental(), "mu_s", (0.3, 0.9))
    hb = [s for s in eq.special if s.type == "HB"][0]
    assert hb.value == pytest.approx(float(vals["HB"]), abs=1e-7)
    o, lam = C.hopf_orbit(fundamental(), "mu_s", hb, "v_a", lam_range=(0.3, 0.9))
    br = C.continue_orbits(fundamental(), "mu_s", (0.3, 0.9), o, lam, max_points=400, resections=0,
                           stop_test=lambda bp, sp: any(s.type == "PD" for s in sp))
    pd = [s for s in br.special if s.type == "PD"][0]
    assert pd.value == pytest.approx(float(vals["PD"]), abs=1e-6)


def test_bad_input():
    with pytest.raises(ValueError, match="param"):
        C.continue_equilibria(fundamental(), "nonsense", (0.3, 0.9))
    with pytest.raises(ValueError, match="range"):
        C.continue_equilibria(fundamental(), "mu_s", (0.5, 0.5))
    with pytest.raises(ValueError, match="ds"):
        C.ContinuationSettings(ds=-1.0)
    with pytest.raises(ValueError, match="start"):
        C.analyse(fundamental(), "mu_s", (0.3, 0.9), start="nowhere")


def test_cli_continue_json(capsys):
    rc = main(["continue", "--preset", "fundamental", "--param", "mu_s", "--range", "0.3", "0.8", "--json",
               "--max-doublings", "0"])
    assert rc == 0
    out = json.loads(capsys.readouterr().out)
    assert out["param"] == "mu_s"
    kinds = [b["kind"] for b in out["branches"]]
    assert kinds[0] == "equilibrium" and "periodic" in kinds
    hb = [s for s in out["special"] if s["type"] == "HB"]
    assert len(hb) == 1 and hb[0]["criticality"] == "supercritical" and hb[0]["lyapunov_coefficient"] < 0
    pt = out["branches"][1]["points"][0]
    assert set(pt) >= {"value", "period", "amplitude", "multipliers", "stable"}


def test_cli_continue_rejects_bad_range(capsys):
    assert main(["continue", "--param", "mu_s", "--range", "0.9", "0.3"]) == 2
    assert "--range" in capsys.readouterr().err
    assert main(["continue", "--param", "bogus", "--range", "0.3", "0.9"]) == 2


def test_hopf_curve_matches_eigenvalue_crossings_along_theta():
    from scipy.optimize import brentq

    base = fundamental()
    th = [18.0, 24.0]
    curve = C.two_parameter_curve(base, "theta_deg", th, "mu_s", (0.05, 1.2), "HB")
    for t, v in zip(th, curve.values):
        b = base.replace(theta_deg=t)
        ref = brentq(lambda m: np.linalg.eigvals(linearise(b.replace(mu_s=m)).A).real.max(), 0.05, 1.2, xtol=1e-13)
        assert v == pytest.approx(ref, abs=1e-8)
    with pytest.raises(ValueError, match="kind"):
        C.two_parameter_curve(base, "theta_deg", th, "mu_s", (0.05, 1.2), "XX")


def test_period_doubling_curve_is_the_large_cycles_first_doubling():
    """The curve follows the simulated large cycle upwards only; its value is where that
    cycle's multiplier passes -1, found again here by a cascade started from a plain
    simulation (the bifurcation chapter's route), and the orbit there has it."""
    from brakelib import model

    base = fundamental(theta_A="text")
    curve = C.two_parameter_curve(base, "theta_deg", [base.theta_deg], "mu_s", (0.3, 0.9), "PD", start="orbit",
                                  at=0.66, approach_from=0.8)
    y = None
    for m in (0.8, 0.76, 0.72, 0.68):
        y = model.simulate(base.replace(mu_s=m), 100.0, n_out=2, y0=y).y[-1]
    large = O.orbit_from_simulation(base.replace(mu_s=0.66).as_system(), "v_a", 0.0, 1, t_transient=100.0,
                                    n_points=64, y0=y)
    _, pds = C.period_doubling_cascade(base, "mu_s", (0.3, 0.9), large, 0.66, max_doublings=1)
    assert curve.values[0] == pytest.approx(pds[0].value, abs=1e-6)
    assert 0.66 < curve.values[0] < 0.9


def test_neimark_sacker_point_has_a_complex_pair_on_the_unit_circle():
    from brakelib.model.presets import real

    rb = real()
    o = O.orbit_from_simulation(rb.as_system(), "v_a", 0.0, 1, n_points=48)
    br = C.continue_orbits(rb, "damping", (0.3, 1.0), o, 1.0, direction=-1, max_points=60)
    ns = [s for s in br.special if s.type == "NS"]
    assert len(ns) == 1 and ns[0].accuracy < 1e-6
    m = ns[0].orbit.multipliers
    k = int(np.argmin(np.abs(np.abs(m) - 1.0)))
    assert abs(abs(m[k]) - 1.0) < 1e-5 and abs(m[k].imag) > 0.1
    # stable above the point, unstable below it
    v = br.values
    assert br.points[0].stable and not br.points[int(np.argmin(v))].stable
