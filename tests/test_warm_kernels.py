"""tools/warm_kernels.py: every task runs (a task that breaks would silently leave its
kernel to be compiled later, in every process at once)."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_every_task_runs_and_reports():
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "warm_kernels.py"), "--jobs", "2"],
                         capture_output=True, text=True, timeout=1200, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    lines = [ln for ln in out.stdout.splitlines() if ln.startswith("warm-kernels: ") and " s" in ln]
    names = ("lyapunov", "poincare", "section flow", "sampled", "criteria")
    assert all(any(ln.startswith(f"warm-kernels: {n} ") for ln in lines) for n in names), out.stdout
    assert "failed" not in out.stdout, out.stdout


def test_bad_jobs_exit_2():
    out = subprocess.run([sys.executable, str(ROOT / "tools" / "warm_kernels.py"), "--jobs", "0"],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 2 and "--jobs=0: must be >= 1" in out.stderr
