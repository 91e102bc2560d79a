"""Every ``drillcosim`` command README.md and docs/*.md show runs, as written, in this process.

The commands are read from the documents' text: the lines of their code blocks that start with
``drillcosim`` (or ``.venv/bin/drillcosim``, after ``&&``), with their indented continuation lines, and
the inline ``drillcosim ...`` spans. Each is read as a synopsis: ``[...]`` optional (nested, ``|`` between
alternatives), ``a|b`` alternative words, ``...`` "more arguments", UPPERCASE placeholders. Then:

* every subcommand it names exists, and every option it shows is one of that subcommand's, with a value
  its choices allow (every alternative, every optional part);
* a complete command (its required arguments all there) parses with every optional part, and runs without
  them (exit 0) in a fresh directory, its placeholders and example files filled from the tables below,
  shortened with ``--set simulation.duration=...`` where it takes ``--set`` and run in this process where
  it takes ``--workers`` (a command line several documents show runs once);
* an inline span that names a command only (``drillcosim reconstruct``), or shows some of its options
  without its required arguments (``drillcosim estimate direct --bit-signals recorded``), is checked as a
  synopsis; in a code block every command must be complete.

A placeholder no table fills fails the test, so a command added to a document must come with a way to run it.
``-h`` of every subcommand runs too.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import itertools
import re
import shlex
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import pytest
from cli_harness import in_process
from repo_paths import ROOT

from cosim.cli import TRACEBACK, parser
from cosim.scenarios.loader import parse_scenario
from cosim.studies.mismatch.user import calibration_scenario
from scenario_helpers import small_data, write_scenario

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: Input placeholders and example file names -> the file of :class:`Files` they stand for (made on first use).
INPUTS = {
    "SCENARIO": "scenario",
    "my_well.toml": "scenario",
    "MEASUREMENTS": "record",
    "m.csv": "record",
    "drilling.csv": "record",
    "swd.npz": "swd",
    "RECORD": "prbs",
    "prbs_test.csv": "prbs",
    "MODEL": "model",
    "SWEEP.toml": "sweep",
    "DrillString.fmu": "fmu2",
    "DrillString-fmi3.fmu": "fmu3",
}
#: Commands whose inputs differ (a file of :class:`Files`, or an embedded scenario's name): the friction fit
#: needs an off-bottom record of a well with side friction; an SSP export a scenario without sensors.
CONTEXT = {
    ("estimate", "friction"): {
        "SCENARIO": "off_bottom",
        "MEASUREMENTS": "off_bottom_record",
        "m.csv": "off_bottom_record",
    },
    ("estimate", "ml"): {"SCENARIO": "network_scenario", "m.csv": "network_record"},
    # an SSP package carries no sensor noise: a scenario without [sensors]
    ("export-ssp",): {"SCENARIO": "stick_slip"},
}
#: Output placeholders (the value of an OUTPUTS option) -> the name written in the command's directory.
OUTPUT_NAMES = {"DIR": "out", "FILE": "out.csv", "MODEL": "model.joblib"}
OUTPUTS = ("-o", "--output", "--swd-out")
#: Value placeholders -> a value (T0 T1: a window of steady off-bottom rotation of the off-bottom record; RUNS:
#: enough short runs for a network train-ml writes, CV R^2 >= 0.5: measured 0.98 for eps, 0.80 for w_f).
VALUES = {
    "RUNS": "20",
    "N": "2",
    "T0": "20",
    "T1": "29",
    "HZ": "2.5",
    "S": "1",
    "SNR": "5",
    "ADDR": "tcp://127.0.0.1:8786",
    "ADDRESS": "tcp://127.0.0.1:8786",
    "LOW": "0.2",
    "HIGH": "20",
    "U": "0.1",
}
#: Every simulation here: s (the geophones' default 10 s window, which `simulate --swd-out` records), cells. A
#: command that takes --set is shortened to it (the fixture's records too).
DURATION, CELLS = 10.0, 100
SHORTEN = ("--set", f"simulation.duration={DURATION}", "--set", f"simulation.cells={CELLS}")
#: What a command that takes --workers runs with when the document gives no executor: this process (a pool's
#: start costs seconds a command).
IN_PROCESS = ("--workers", "1")


class Files:
    """The files the placeholders stand for, each made on first use, from the ones before it: the scenario
    (the paper's well in sandstone, 10 s, 100 cells, SNR 5 sensors, no estimators); its measurement file and
    SWD record (``simulate``); the calibration record of its well (the PRBS drive, ``simulate``); the tests'
    shared network (conftest.small_ml_model), its scenario and a record of it (``estimate ml``); a sweep;
    the off-bottom record (``simulate off_bottom``, 30 s); the FMI 2.0 and 3.0 FMUs (``fmu build``)."""

    def __init__(self, root: Path, network: dict[str, Path]) -> None:
        self.root = root
        self.network = network

    def _run(self, *args: str) -> None:
        result = in_process(*args)
        assert result.returncode == 0, f"drillcosim {' '.join(args)}: {result.stderr}"

    @cached_property
    def scenario(self) -> str:
        return str(write_scenario(self.root / "scenario.toml", small_data(DURATION, CELLS)))

    @cached_property
    def record(self) -> str:
        path, swd = self.root / "m.csv", self.root / "swd.npz"
        self._run("simulate", self.scenario, "-o", str(path), "--swd-out", str(swd))
        return str(path)

    @cached_property
    def swd(self) -> str:
        return str(Path(self.record).with_name("swd.npz"))

    @cached_property
    def prbs(self) -> str:
        scenario = calibration_scenario(parse_scenario(small_data(DURATION, CELLS)))
        path = self.root / "prbs.csv"
        self._run("simulate", str(write_scenario(self.root / "prbs.toml", scenario.data)), "-o", str(path))
        return str(path)

    @property
    def model(self) -> str:
        return str(self.network["model"])

    @property
    def network_scenario(self) -> str:
        return str(self.network["scenario"])

    @cached_property
    def network_record(self) -> str:
        path = self.root / "network.csv"
        self._run("simulate", self.network_scenario, "-o", str(path))
        return str(path)

    @cached_property
    def sweep(self) -> str:
        path = self.root / "sweep.toml"
        path.write_text(
            f'base = "{self.scenario}"\nmethod = "grid"\n[[parameters]]\nname = "bit.zeta"\nvalues = [0.6]\n'
        )
        return str(path)

    @cached_property
    def off_bottom_record(self) -> str:
        path = self.root / "off.csv"
        self._run(
            "simulate",
            "off_bottom",
            "-o",
            str(path),
            "--set",
            "simulation.duration=30.0",
            "--set",
            f"simulation.cells={CELLS}",
        )
        return str(path)

    @cached_property
    def fmu2(self) -> str:
        return self._fmu(2, "DrillString.fmu")

    @cached_property
    def fmu3(self) -> str:
        return self._fmu(3, "DrillString-fmi3.fmu")

    def _fmu(self, version: int, name: str) -> str:
        self._run("fmu", "build", "--fmi-version", str(version), "-o", str(self.root / name))
        return str(self.root / name)


# ---- Reading the documents.


@dataclass(frozen=True)
class Documented:
    """One command as a document shows it."""

    where: str  # file:line
    text: str  # from "drillcosim" on, without it
    block: bool  # in a code block (must be complete) or inline


def _code_commands(path: Path) -> list[Documented]:
    out, block, lines = [], False, path.read_text().splitlines()
    for number, line in enumerate(lines, 1):
        if line.lstrip().startswith("```"):
            block = not block
            continue
        match = re.match(r"\s*(?:.*&&\s*)?(?:\S*/)?drillcosim\s+(.*)", line) if block else None
        if not match:
            continue
        text = match.group(1)
        for following in lines[number:]:  # continuation lines: indented options
            if not re.match(r"\s+[\[-]", following):
                break
            text += " " + following.strip()
        out.append(Documented(f"{path.name}:{number}", re.sub(r"\s+#.*$", "", text).strip(), True))
    return out


def _inline_commands(path: Path) -> list[Documented]:
    text = path.read_text()
    prose = re.sub(r"```.*?```", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.DOTALL)
    out = []
    for m in re.finditer(r"(?<!`)`([^`]+)`(?!`)", prose):
        command = re.search(r"(?:^|\s)drillcosim\s+(.*)", " ".join(m.group(1).split()))
        if command:
            out.append(Documented(f"{path.name}:{prose.count(chr(10), 0, m.start()) + 1}", command.group(1), False))
    return out


def documented_commands() -> list[Documented]:
    return [c for doc in DOCS for c in (*_code_commands(doc), *_inline_commands(doc))]


# ---- A synopsis: words, optional groups and alternatives.


@dataclass(frozen=True)
class Group:
    """``[a | b c]``: optional, one of its alternatives (each a list of items)."""

    alternatives: tuple[tuple, ...]


def _tokens(text: str) -> list[str]:
    """Shell words (quotes removed), with the brackets at their ends split off (not those inside quotes)."""
    out = []
    for raw in shlex.split(text.replace("\\|", "|"), posix=False):
        opening = len(raw) - len(raw.lstrip("["))
        tail = raw[max(raw.rfind("'"), raw.rfind('"')) + 1 :]
        closing = min(len(tail) - len(tail.rstrip("]")), len(raw) - opening)
        core = raw[opening : len(raw) - closing]
        out += ["["] * opening + ([shlex.split(core)[0]] if core else []) + ["]"] * closing
    return out


def parse_synopsis(text: str) -> tuple:
    """The items of a synopsis: words and :class:`Group` s."""
    tokens = _tokens(text)

    def sequence(i: int, inside: bool) -> tuple[list[tuple], int]:
        alternatives, items = [], []
        while i < len(tokens):
            token = tokens[i]
            if token == "[":
                group, i = sequence(i + 1, True)
                items.append(Group(tuple(group)))
                continue
            if token == "]" and inside:
                return [*alternatives, tuple(items)], i + 1
            if token == "|" and inside:
                alternatives.append(tuple(items))
                items = []
            else:
                items.append(token)
            i += 1
        assert not inside, f"unclosed [ in {text!r}"
        return [tuple(items)], i

    return sequence(0, False)[0][0]


def _words(item: object, include: bool) -> list[list[str]]:
    """The word lists one item stands for: a word's alternatives ``a|b``; a group's alternatives, or
    nothing unless ``include``."""
    if isinstance(item, Group):
        return [w for alternative in item.alternatives for w in _expand(alternative)] if include else [[]]
    return [[word] for word in item.split("|")] if item != "|" else [[item]]


def _expand(items: tuple, included: int | None = -1) -> list[list[str]]:
    """The word lists of a sequence: its groups included (``included`` -1, nested ones with them), left out
    (None), or only the one at index ``included``."""
    return [
        sum(choice, [])
        for choice in itertools.product(
            *(_words(item, included == -1 or i == included) for i, item in enumerate(items))
        )
    ]


def base_forms(items: tuple) -> list[list[str]]:
    """The synopsis without its optional groups (one list per word alternative)."""
    return _expand(items, None)


def optional_forms(items: tuple) -> list[list[str]]:
    """The synopsis with each optional group in turn, each of its alternatives, nested groups included."""
    return [w for i, item in enumerate(items) if isinstance(item, Group) for w in _expand(items, i)]


# ---- The command line's parsers.


def _subparsers(p: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    actions = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
    return dict(actions[0].choices) if actions else {}


def command_parser(words: list[str]) -> tuple[argparse.ArgumentParser, tuple[str, ...]]:
    """The parser of the subcommand ``words`` start with, and its path (e.g. ("estimate", "direct"))."""
    p, path = parser(words[:1]), []
    for word in words:
        sub = _subparsers(p)
        if not sub:
            break
        assert word in sub, f"'{' '.join([*path, word])}': no such subcommand (have {', '.join(sub)})"
        p, path = sub[word], [*path, word]
    return p, tuple(path)


def every_subcommand() -> list[tuple[str, ...]]:
    """The path of every subcommand (``("run",)``, ``("estimate", "direct")``, ...)."""
    paths = []
    for name in _subparsers(parser()):
        actions = _subparsers(command_parser([name])[0])
        paths += [(name, action) for action in actions] if actions else [(name,)]
    return paths


def check_options(words: list[str], where: str) -> None:
    """Every option in ``words`` is one of its subcommand's, and a literal value one its choices allow."""
    p, path = command_parser(words)
    actions = {**parser([])._option_string_actions, **p._option_string_actions}  # drillcosim's own: anywhere
    rest = words[len(path) :]
    for i, word in enumerate(rest):
        if not word.startswith("-") or word in ("-", "..."):
            continue
        option = word.split("=", 1)[0]
        assert option in actions, f"{where}: drillcosim {' '.join(path)} has no option {option}"
        choices = actions[option].choices
        value = rest[i + 1] if i + 1 < len(rest) else None
        if choices is not None and value is not None and not _placeholder(value) and value != "...":
            assert _value(value, actions[option]) in choices, f"{where}: {option} {value}: allowed {choices}"


def _value(text: str, action: argparse.Action) -> object:
    return action.type(text) if callable(action.type) else text


def _placeholder(word: str) -> bool:
    return bool(re.fullmatch(r"[A-Z][A-Z0-9_]*", word))


def _parses(argv: list[str]) -> str | None:
    """None if ``argv`` parses, else argparse's message."""
    argv = [w for w in argv if w != TRACEBACK]  # taken by main before argparse, anywhere on the line
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            parser(argv).parse_args(argv)
        except SystemExit as e:
            return err.getvalue().strip() or f"exit {e.code}"
    return None


def fill(words: list[str], path: tuple[str, ...], files: Files, where: str) -> list[str]:
    """``words`` with their placeholders and example files replaced (outputs by a name in the current directory)."""
    inputs = {**INPUTS, **CONTEXT.get(path, {})}
    out = []
    for i, word in enumerate(words):
        if i > 0 and words[i - 1] in OUTPUTS:
            out.append(OUTPUT_NAMES.get(word, word))
        elif word in inputs:
            value = inputs[word]
            out.append(getattr(files, value) if hasattr(Files, value) else value)
        elif word in VALUES:
            out.append(VALUES[word])
        else:
            assert not _placeholder(word), f"{where}: placeholder {word}: no table of this test file fills it"
            out.append(word)
    return out


# ---- The tests.

COMMANDS = documented_commands()


def test_the_documents_show_commands():
    """The reading finds the commands (a broken pattern would pass every test below)."""
    assert len([c for c in COMMANDS if c.block]) >= 20
    assert {c.text.split()[0] for c in COMMANDS} >= {
        "run",
        "simulate",
        "reconstruct",
        "estimate",
        "train-ml",
        "sweep",
        "study",
        "fmu",
    }


@pytest.fixture(scope="module")
def files(tmp_path_factory, small_ml_model) -> Files:
    return Files(tmp_path_factory.mktemp("doc_files"), small_ml_model)


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: f"{c.where} {c.text[:60]}")
def test_documented_command(command, files, tmp_path, monkeypatch):
    items = parse_synopsis(command.text)
    runs, variants = base_forms(items), optional_forms(items)
    if runs[0][0].startswith("-"):  # an option of drillcosim itself (--version), no subcommand
        top = parser([])._option_string_actions
        for words in runs:
            assert words[0] in top, f"{command.where}: drillcosim has no option {words[0]}"
            result = in_process(*words)
            assert result.returncode == 0, f"{command.where}: drillcosim {' '.join(words)}: {result.stderr}"
        return
    for words in (*runs, *variants):
        check_options(words, command.where)
    path = command_parser(runs[0])[1]
    if "..." in runs[0] or (runs[0] == list(path) and not command.block):
        assert not command.block, f"{command.where}: '...' in a code block's command: write it out"
        return  # a synopsis or a command's name: its words and options checked above, its -h below
    missing = _parses(fill(runs[0], path, files, command.where))
    if missing and "the following arguments are required" in missing and not command.block:
        return  # some options of a command, shown in prose: checked above
    assert missing is None, f"{command.where}: drillcosim {command.text}: {missing}"
    for words in variants:
        argv = fill(words, path, files, command.where)
        assert "..." in words or _parses(argv) is None, f"{command.where}: drillcosim {' '.join(argv)}: {_parses(argv)}"
    for number, words in enumerate(runs):
        run_dir = tmp_path / f"run{number}"
        run_dir.mkdir()
        monkeypatch.chdir(run_dir)
        run_documented(fill(words, path, files, command.where), command.where, monkeypatch)


#: The command lines run so far in this process (as run: filled, shortened) -> where the documents first show it.
#: Several documents show the same command (``drillcosim run -o out``): it runs once, its checks hold for all.
RAN: dict[tuple[str, ...], str] = {}


def run_documented(argv: list[str], where: str, monkeypatch) -> None:
    """Run ``argv`` (shortened where it takes --set, in this process where it takes --workers) unless the same
    command line ran for another document's command (:data:`RAN`): exit 0; and a command with ``--smoother``
    not given reconstructs with the default its help states."""
    from estimators.reconstruction import BitReconstructor

    p = command_parser(argv)[0]
    options = p._option_string_actions
    if "--set" in options:
        argv = [*argv, *SHORTEN]
    if "--workers" in options and not {"--workers", "--scheduler"} & set(argv):
        argv = [*argv, *IN_PROCESS]
    if tuple(argv) in RAN:
        return  # ran for RAN[argv], in a directory of its own as this one: the same outcome
    smoothers: list[str] = []
    fit = BitReconstructor.fit

    def spy(self, *args, **kwargs):
        smoothers.append(self.smoother or "none")
        return fit(self, *args, **kwargs)

    monkeypatch.setattr(BitReconstructor, "fit", spy)
    result = in_process(*argv)
    assert result.returncode == 0, f"{where}: drillcosim {' '.join(argv)}: {result.stderr}"
    if "--smoother" in options and not {"--smoother", "--cutoff"} & set(argv):
        stated = re.search(r"default: (\w+)", options["--smoother"].help).group(1)
        assert set(smoothers) <= {stated}, (
            f"{where}: drillcosim {' '.join(argv)}: -h says --smoother defaults to {stated}; it used {smoothers}"
        )
    RAN[tuple(argv)] = where


@pytest.mark.parametrize("path", every_subcommand(), ids=" ".join)
def test_every_subcommand_help_runs(path):
    result = in_process(*path, "-h")
    assert result.returncode == 0 and result.stdout.startswith("usage: drillcosim"), result.stderr
