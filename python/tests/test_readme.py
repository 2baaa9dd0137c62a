"""The README's "From Python" lines run as written, from the repository root."""

from __future__ import annotations

import contextlib
import io

from conftest import ROOT


def test_readme_from_python_runs(monkeypatch):
    text = (ROOT / "README.md").read_text()
    section = text.split("\n## From Python\n", 1)[1].split("\n## ", 1)[0]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) == 5
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {})
    lines = out.getvalue().splitlines()
    assert lines[0].startswith("(5, 182, 3, 4, 256) complex64")
    assert "radartrack" in lines[1] and "doppler-interp" in lines[1]
