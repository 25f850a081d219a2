#!/usr/bin/env python3
"""Execute the book's notebooks with papermill, in ``_toc.yml`` order.

    python tools/run_notebooks.py                          # all -> _build/executed/book/
    python tools/run_notebooks.py --in-place               # maintainer: refresh the committed notebooks
    python tools/run_notebooks.py --only fundamental --run -p mu_s 0.9
                                                           # one run -> its own _build/runs/<name>-<time>/

Each notebook runs with the working directory ``book/`` and the ``python3``
kernel (the venv's interpreter). Executed notebooks go to ``--output-dir`` (default
``_build/executed/book``), so building the book never modifies the clone; only
``--in-place`` overwrites the committed notebooks (that nbval compares against).
``--run`` puts each notebook in a fresh folder ``_build/runs/<name>-<YYYYmmdd-HHMMSS>/``
so a run never replaces an earlier one, and renders it as a web page there
(``html/<name>.html``, with the book's style; references to other chapters stay
unresolved). Figures (PNG) and their data (CSV, NPZ) go
to a ``figures/`` folder beside each executed notebook (``BRAKELIB_FIG_DIR``;
``_build/figures`` for ``--in-place``).

Parameters: ``-p NAME VALUE`` (a number, ``True``/``False``/``None``, else a
string), ``-r NAME VALUE`` (always a string) and ``-y YAML``, read with YAML 1.2
numbers, so ``3.0e7`` is a float. An error in a notebook (a misspelt or mistyped
parameter, say) is reported in one line naming it; the output notebook shows the
failing cell.
"""
from __future__ import annotations

import argparse
import datetime
import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
import booktoc  # noqa: E402

ROOT = booktoc.ROOT
BOOK = ROOT / "book"
EXECUTED = ROOT / "_build" / "executed" / "book"
RUNS = ROOT / "_build" / "runs"


class _Yaml12Loader(yaml.SafeLoader):
    """SafeLoader that reads YAML 1.2 floats (``3.0e7``, ``1e-3``), which YAML 1.1
    would leave as strings."""


_Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?[0-9][0-9_]*(?:\.[0-9_]*(?:[eE][-+]?[0-9]+)?|[eE][-+]?[0-9]+)
                    |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def read_yaml(text: str) -> dict:
    """A ``-y`` argument: a YAML mapping with YAML 1.2 numbers."""
    try:
        data = yaml.load(text, Loader=_Yaml12Loader)
    except yaml.YAMLError as e:
        raise SystemExit(f"run_notebooks: -y {text!r}: invalid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict):
        raise SystemExit(f"run_notebooks: -y {text!r}: expected a mapping NAME: VALUE")
    return data


def read_value(text: str):
    """A ``-p`` value, as papermill reads it, but accepting every float spelling."""
    if text in ("True", "False"):
        return text == "True"
    if text == "None":
        return None
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def parse(argv):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", action="append", metavar="NAME", default=[],
                    help="notebook name (book/NAME.ipynb); may be repeated")
    where = ap.add_mutually_exclusive_group()
    where.add_argument("--output-dir", metavar="DIR", help=f"write executed copies here (default {EXECUTED.relative_to(ROOT)})")
    where.add_argument("--in-place", action="store_true", help="overwrite the committed notebooks (maintainers)")
    where.add_argument("--run", action="store_true", help="one fresh folder per notebook under _build/runs/")
    ap.add_argument("--kernel", default="python3")
    ap.add_argument("--jobs", type=int, default=1, metavar="N",
                    help="run up to N notebooks at once (each in its own process; not with --run)")
    ap.add_argument("-p", "--parameters", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"))
    ap.add_argument("-r", "--parameters_raw", nargs=2, action="append", default=[], metavar=("NAME", "VALUE"))
    ap.add_argument("-y", "--parameters_yaml", action="append", default=[], metavar="YAML")
    a = ap.parse_args(argv)
    if a.jobs < 1:
        ap.error(f"--jobs {a.jobs}: must be at least 1")
    return a


def select(only):
    nbs = booktoc.notebooks()
    if not only:
        return nbs
    chosen = []
    for name in only:
        stem = Path(name).stem
        path = BOOK / f"{stem}.ipynb"
        if not path.is_file():
            known = ", ".join(p.stem for p in nbs) or "none"
            sys.exit(f"run_notebooks: no notebook book/{stem}.ipynb (in the toc: {known})")
        chosen.append(path)
    return chosen


def run_folder(stem: str) -> Path:
    """A new folder ``_build/runs/<stem>-<time>[-n]`` (never an existing one)."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    folder, n = RUNS / f"{stem}-{stamp}", 1
    while folder.exists():
        n += 1
        folder = RUNS / f"{stem}-{stamp}-{n}"
    folder.mkdir(parents=True)
    return folder


def parameters(a) -> dict:
    params: dict = {}
    for y in a.parameters_yaml:
        params.update(read_yaml(y))
    for k, v in a.parameters:
        params[k] = read_value(v)
    for k, v in a.parameters_raw:
        params[k] = v
    return params


def execute(nb: Path, out: Path, params: dict, kernel: str, figures: Path) -> str | None:
    """Run one notebook; None on success, else the error in one line."""
    import papermill
    from papermill.exceptions import PapermillExecutionError

    os.environ["BRAKELIB_FIG_DIR"] = str(figures)
    try:
        papermill.execute_notebook(str(nb), str(out), parameters=params, cwd=str(BOOK), kernel_name=kernel,
                                   progress_bar=False)
    except PapermillExecutionError as e:
        return f"{e.ename}: {e.evalue}"
    return None


def render_html(out: Path) -> Path | None:
    """Render the executed notebook ``out`` as one page beside it (jupyter-book's
    single-page build, with the book's configuration and style); returns the page,
    or None (with the reason printed) if it could not be built."""
    folder = out.parent
    (folder / "book").mkdir(exist_ok=True)
    shutil.copy2(BOOK / "references.bib", folder / "book" / "references.bib")
    if (ROOT / "_static").is_dir():
        shutil.copytree(ROOT / "_static", folder / "_static", dirs_exist_ok=True)
    jb = Path(sys.executable).with_name("jupyter-book")
    cmd = [str(jb), "build", str(out), "--config", str(ROOT / "_config.yml"), "--path-output", str(folder)]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    except (OSError, subprocess.TimeoutExpired) as e:
        print(f"run_notebooks: no HTML rendering ({e})", file=sys.stderr)
        return None
    html = folder / "_build" / "_page" / out.stem / "html"
    if done.returncode != 0 or not (html / f"{out.stem}.html").is_file():
        print(f"run_notebooks: no HTML rendering (jupyter-book exit {done.returncode}; log in {folder / 'html.log'})",
              file=sys.stderr)
        (folder / "html.log").write_text(done.stdout + done.stderr)
        return None
    target = folder / "html"
    if target.exists():
        shutil.rmtree(target)
    shutil.move(str(html), target)
    shutil.rmtree(folder / "_build", ignore_errors=True)
    if (folder / "figures").is_dir():  # the captions link data/<file>
        shutil.copytree(folder / "figures", target / "data")
    return target / f"{out.stem}.html"


def main(argv=None) -> int:
    a = parse(argv)
    nbs = select(a.only)
    if not nbs:
        print("run_notebooks: no notebooks listed in _toc.yml exist yet; nothing to run")
        return 0
    params = parameters(a)
    outdir = None if (a.in_place or a.run) else Path(a.output_dir or EXECUTED).resolve()
    if outdir:
        outdir.mkdir(parents=True, exist_ok=True)

    if a.jobs > 1 and len(nbs) > 1 and not a.run:
        return run_parallel(nbs, a, argv if argv is not None else sys.argv[1:])
    timings, failed = [], None
    total0 = time.perf_counter()
    for nb in nbs:
        out = nb if a.in_place else (run_folder(nb.stem) if a.run else outdir) / nb.name
        print(f"run_notebooks: {nb.relative_to(ROOT)} -> {os.path.relpath(out, ROOT)}", flush=True)
        t0 = time.perf_counter()
        figures = (ROOT / "_build" / "figures") if a.in_place else out.parent / "figures"
        error = execute(nb, out, params, a.kernel, figures)
        dt = time.perf_counter() - t0
        timings.append((nb.name, dt, error))
        if error:
            failed = nb
            print(f"run_notebooks: {nb.name}: {error}", file=sys.stderr)
            print(f"run_notebooks: the failing cell is shown in {os.path.relpath(out, ROOT)}", file=sys.stderr)
            break
        print(f"run_notebooks: {nb.name}: ok in {dt:.1f} s; figures in {os.path.relpath(figures, ROOT)}/", flush=True)
        if a.run:
            page = render_html(out)
            if page is not None:
                print(f"run_notebooks: rendered {os.path.relpath(page, ROOT)}", flush=True)
    if len(nbs) > 1:
        print("run_notebooks: timings")
        for name, dt, error in timings:
            print(f"  {name:<32s} {dt:8.1f} s  {'FAILED' if error else 'ok'}")
        print(f"  {'total':<32s} {time.perf_counter() - total0:8.1f} s")
    return 1 if failed is not None else 0


TIMES = ROOT / "_build" / "cache" / "notebook_seconds.json"


def run_parallel(nbs, a, argv) -> int:
    """``--jobs N``: each notebook in its own ``run_notebooks.py --only NAME`` process,
    N at a time, the longest first (by the seconds recorded in the last parallel run,
    else by the committed notebook's recorded durations), so that the
    cores stay busy while one chapter runs serial cells. Stops starting new ones after
    a failure; the exit status is 1 if any failed."""
    import json
    from concurrent.futures import ThreadPoolExecutor

    base = []
    skip = False
    for x in argv:  # the same arguments, without --only/--jobs
        if skip:
            skip = False
            continue
        if x in ("--only", "--jobs"):
            skip = True
            continue
        if x.startswith(("--only=", "--jobs=")):
            continue
        base.append(x)
    try:
        known = json.loads(TIMES.read_text())
    except (OSError, ValueError):
        known = {}
    order = booktoc.heaviest_first(nbs, known)
    failed: list[str] = []
    seconds: dict[str, float] = {}

    def one(nb):
        if failed:
            return nb, None
        t0 = time.perf_counter()
        done = subprocess.run([sys.executable, __file__, "--only", nb.stem, *base], capture_output=True, text=True)
        seconds[nb.stem] = time.perf_counter() - t0
        sys.stdout.write(done.stdout)
        sys.stderr.write(done.stderr)
        if done.returncode != 0:
            failed.append(nb.name)
        return nb, done.returncode

    total0 = time.perf_counter()
    with ThreadPoolExecutor(max_workers=a.jobs) as pool:
        results = list(pool.map(one, order))
    codes = dict(results)
    print(f"run_notebooks: timings ({a.jobs} at a time)")
    for nb in nbs:
        rc = codes.get(nb)
        status = "not run" if rc is None else ("ok" if rc == 0 else "FAILED")
        print(f"  {nb.name:<32s} {seconds.get(nb.stem, 0.0):8.1f} s  {status}")
    print(f"  {'total':<32s} {time.perf_counter() - total0:8.1f} s")
    if not failed:
        TIMES.parent.mkdir(parents=True, exist_ok=True)
        TIMES.write_text(json.dumps(seconds, indent=1))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
