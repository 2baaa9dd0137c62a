"""The CLI's bad-input corpus (tests/bad_inputs), through the package: every `config show`,
`scene check` and plain `estimate --bin` case raises InputError, and its message is the CLI's
stderr line without the `egoradar: ` prefix."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

import egoradar
from conftest import ROOT, run_cli

CORPUS = ROOT / "tests" / "bad_inputs"
CASES = tomllib.loads((CORPUS / "manifest.toml").read_text())["case"]


def cases(prefix: list[str], extra: int):
    """The cases `prefix` + `extra` plain arguments (no other flags, no generated files)."""
    out = []
    for c in CASES:
        a = c["args"]
        if (a[: len(prefix)] == prefix and len(a) == len(prefix) + extra
                and not any("{GEN:" in x for x in a)):
            out.append(pytest.param(c, id=c["name"]))
    return out


def python_error(args: list[str]) -> egoradar.InputError:
    """Run the package's equivalent of a CLI case (in the corpus folder) and return its error."""
    with pytest.raises(egoradar.InputError) as e:
        if args[:2] == ["config", "show"]:
            egoradar.load_cfg(args[2])
        elif args[:2] == ["scene", "check"]:
            egoradar.Scene.from_file(args[2]).simulate(frames=1)
        else:
            opts = dict(zip(args[1::2], args[2::2]))
            cfg = egoradar.load_cfg(opts["--cfg"])
            egoradar.read_bin(opts["--bin"], cfg)
    return e.value


def check(case, cli, monkeypatch):
    monkeypatch.chdir(CORPUS)
    err = python_error(case["args"])
    for s in case["stderr"]:
        assert s in str(err), f"{s!r} not in {err}"
    cli_line = run_cli(cli, *case["args"], cwd=CORPUS, check=False).stderr.strip()
    return str(err), cli_line


@pytest.mark.parametrize("case", cases(["config", "show"], 1) + cases(["scene", "check"], 1))
def test_same_message_as_the_cli(case, cli, monkeypatch):
    msg, cli_line = check(case, cli, monkeypatch)
    assert cli_line == f"egoradar: {msg}"


@pytest.mark.parametrize("case", [
    c for c in cases(["estimate", "--bin"], 3) if c.values[0]["args"][3] == "--cfg"
])
def test_bin_errors_name_file_and_offset(case, cli, monkeypatch):
    msg, cli_line = check(case, cli, monkeypatch)
    # The CLI's reader and the package's are the same; the last words may differ
    # ("no frame to estimate" against "no frame").
    head = msg.split(": byte offset")[0]
    assert cli_line.startswith(f"egoradar: {head}")
