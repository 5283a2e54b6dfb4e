"""The fuzz session ends with a table of how many cases each property ran (the issue asks)."""
from fuzz_helpers import CASES, EXAMPLES, EXPLORING


def pytest_terminal_summary(terminalreporter):
    if not CASES:
        return
    write = terminalreporter.write_line
    write("")
    mode = "FUZZ_EXAMPLES run, random" if EXPLORING else "default run, derandomized"
    write(f"fuzz cases run (max_examples={EXAMPLES} per property; {mode}):")
    for name, count in sorted(CASES.items()):
        write(f"  {name:72s} {count:8d}")
    # "(accepted)" lines are the subset of a property's cases that passed every check.
    total = sum(count for name, count in CASES.items() if not name.endswith("(accepted)"))
    write(f"  {'total cases':72s} {total:8d}")
