"""tools/warm_kernels.py: every task runs (a task that breaks would silently leave its
kernel to be compiled later, by every process at once). The tasks run in this worker:
they compile or load the brake's kernels, which its other tests use anyway."""
import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

TOOL = Path(__file__).resolve().parent.parent / "tools" / "warm_kernels.py"
_spec = importlib.util.spec_from_file_location("warm_kernels", TOOL)
warm_kernels = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(warm_kernels)


@pytest.mark.parametrize("name", list(warm_kernels.TASKS))
def test_every_task_runs(name):
    got, seconds, err = warm_kernels._run(name)
    assert got == name and seconds >= 0 and err == ""


def test_bad_jobs_exit_2():
    out = subprocess.run([sys.executable, str(TOOL), "--jobs", "0"], capture_output=True, text=True)
    assert out.returncode == 2 and "--jobs=0: must be >= 1" in out.stderr
