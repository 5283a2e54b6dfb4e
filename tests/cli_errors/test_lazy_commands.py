"""hil_sim.cli_dispatch imports a command's module only when that command runs: `--help` lists every
command without importing one, and a module that fails to import fails only its own command."""
import subprocess
import sys
import textwrap

import pytest

from hil_sim.cli_dispatch import dispatch

GOOD = textwrap.dedent('''
    def configure(parser):
        parser.add_argument("--n", type=int, default=1)

    def run(args):
        print(f"good ran with n={args.n}")
        return 0
''')
BROKEN = "import a_module_that_does_not_exist_anywhere\n"


@pytest.fixture
def commands(tmp_path, monkeypatch):
    (tmp_path / "lazy_good_cmd.py").write_text(GOOD)
    (tmp_path / "lazy_broken_cmd.py").write_text(BROKEN)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in ("lazy_good_cmd", "lazy_broken_cmd"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    return {"good": ("lazy_good_cmd", "a command that works"), "broken": ("lazy_broken_cmd", "a broken module")}


def test_a_broken_command_module_does_not_kill_the_others(commands, capsys):
    assert dispatch("prog", "test", commands, ["good", "--n", "3"]) == 0
    assert capsys.readouterr().out == "good ran with n=3\n"
    assert "lazy_broken_cmd" not in sys.modules


def test_the_broken_command_itself_fails_with_one_line_naming_its_module(commands, capsys):
    assert dispatch("prog", "test", commands, ["broken"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("prog: error: command 'broken' is unavailable: lazy_broken_cmd failed to load")
    assert "a_module_that_does_not_exist_anywhere" in err


def test_help_lists_every_command_and_imports_none(commands, capsys):
    with pytest.raises(SystemExit) as exit_info:
        dispatch("prog", "test", commands, ["--help"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert "a command that works" in out and "a broken module" in out
    assert "lazy_good_cmd" not in sys.modules and "lazy_broken_cmd" not in sys.modules


def test_auv_hil_help_imports_no_command_module():
    code = ("import sys\nfrom hil_sim.cli_hil import main\ntry:\n    main(['--help'])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.startswith('hil_sim.commands.')), file=sys.stderr)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert "bench" in done.stdout and "report" in done.stdout
    assert done.stderr.strip() == "[]"
