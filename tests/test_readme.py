"""Every command shown in README.md runs, so a broken example fails the tests.

The fenced blocks of README.md are extracted and each command is exercised:

- ``brakelib ...`` / ``.venv/bin/brakelib ...`` (``bash`` and ``console`` blocks): run
  in-process through :func:`brakelib.cli.main` in a scratch directory holding the
  README's ``toml`` block as ``brake.toml``; exit status 0, the files named by
  ``-o``/``--csv``/``--plot`` written, and a ``console`` block's shown output equal
  to the real output (numbers to the printed digits).
- ``make run NB=... ARGS=...``: the cheap variant. Running a notebook takes minutes,
  so the test checks what makes such a command fail: the notebook exists and every
  ``-p NAME VALUE`` / ``-y YAML`` name is a parameter its ``parameters`` cell declares.
- ``make book`` and ``make test``: these are what CI runs (``make test`` is the CI
  job and builds the book), so they are exercised there; here the Makefile must
  define both targets.
- the ``python`` block: executed.

Any other command fails the test until a mapping for it is added here.
"""
from __future__ import annotations

import contextlib
import io
import json
import re
import shlex
from pathlib import Path

import pytest

from brakelib.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
FENCE = re.compile(r"^```([\w-]*)[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)
SHELL = ("bash", "sh", "shell", "console")
NUMBER = re.compile(r"^[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?%?$")


def blocks(lang: str | tuple[str, ...]) -> list[str]:
    langs = (lang,) if isinstance(lang, str) else lang
    return [body for info, body in FENCE.findall(README) if info in langs]


def shell_commands() -> list[tuple[str, str | None]]:
    """(command, shown output or None) for every command of the shell blocks."""
    found = []
    for info, body in FENCE.findall(README):
        if info not in SHELL:
            continue
        if info == "console":
            cmd, out = None, []
            for line in body.splitlines():
                if line.startswith("$ "):
                    if cmd:
                        found.append((cmd, "\n".join(out)))
                    cmd, out = line[2:], []
                else:
                    out.append(line)
            if cmd:
                found.append((cmd, "\n".join(out)))
        else:
            found += [(line, None) for line in body.splitlines() if line.strip() and not line.startswith("#")]
    return found


COMMANDS = shell_commands()


def run_cli(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(argv)
    return rc, out.getvalue(), err.getvalue()


def same_output(shown: str, got: str) -> None:
    """Line by line, token by token; numbers equal to the digits shown."""
    shown_lines, got_lines = shown.strip().splitlines(), got.strip().splitlines()
    assert len(shown_lines) == len(got_lines), got
    for s, g in zip(shown_lines, got_lines):
        st, gt = s.split(), g.split()
        assert len(st) == len(gt), (s, g)
        for a, b in zip(st, gt):
            if NUMBER.match(a) and NUMBER.match(b):
                digits = len(re.sub(r"[^\d]", "", a.split("e")[0].split("E")[0].lstrip("-+0.")))
                x, y = float(a.rstrip("%")), float(b.rstrip("%"))
                assert abs(x - y) <= 0.51 * 10 ** -max(digits - 1, 0) * max(abs(x), 1e-300), (s, g)
            else:
                assert a == b, (s, g)


def notebook_parameters(name: str) -> list[str]:
    from brakelib.book.notebook import assigned_names

    nb = json.loads((ROOT / "book" / f"{name}.ipynb").read_text())
    cells = [c for c in nb["cells"] if "parameters" in c.get("metadata", {}).get("tags", [])]
    assert len(cells) == 1, f"book/{name}.ipynb: one cell tagged 'parameters' expected"
    return assigned_names("".join(cells[0]["source"]))


@pytest.fixture()
def scratch(tmp_path, monkeypatch):
    (toml,) = blocks("toml")
    (tmp_path / "brake.toml").write_text(toml)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_readme_has_commands():
    names = {shlex.split(c)[0] for c, _ in COMMANDS}
    assert {"brakelib", "make"} <= {n.rsplit("/", 1)[-1] for n in names}


@pytest.mark.parametrize("command,shown", COMMANDS, ids=[c for c, _ in COMMANDS])
def test_readme_command(scratch, command, shown):
    words = shlex.split(command, comments=True)
    prog = words[0]
    if prog.rsplit("/", 1)[-1] == "brakelib":
        rc, out, err = run_cli(words[1:])
        assert rc == 0, err
        for opt in ("-o", "--output", "--csv", "--plot"):
            if opt in words:
                path = scratch / words[words.index(opt) + 1]
                assert path.is_file() and path.stat().st_size > 0, (opt, path)
        if shown is not None:
            same_output(shown, out)
        return
    if prog == "make" and words[1:] in (["book"], ["test"]):
        assert re.search(rf"^{words[1]}:", (ROOT / "Makefile").read_text(), re.MULTILINE)
        return
    if prog == "make" and words[1] == "run":
        import yaml

        opts = dict(w.split("=", 1) for w in words[2:])
        declared = notebook_parameters(opts["NB"])
        args = shlex.split(opts.get("ARGS", ""))
        names = []
        i = 0
        while i < len(args):
            if args[i] in ("-p", "-r"):
                names.append(args[i + 1])
                i += 3
            elif args[i] == "-y":
                names += list(yaml.safe_load(args[i + 1]))
                i += 2
            else:
                pytest.fail(f"unmapped make run argument {args[i]!r} in {command!r}")
        assert names, command
        unknown = [n for n in names if n not in declared]
        assert not unknown, f"{command}: {unknown} not among book/{opts['NB']}.ipynb's parameters {declared}"
        return
    pytest.fail(f"README command {command!r} is not exercised: map it in tests/test_readme.py")


def test_readme_python_block(capsys):
    for code in blocks("python"):
        exec(compile(code, "README.md", "exec"), {})
    assert capsys.readouterr().out.strip()
