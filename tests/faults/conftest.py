"""The fault session ends with the totals the issue asks for: faults injected, frames refused.

Test-only bookkeeping: every FaultyLink, ByteStreamFault, SignatureVerifier, SysidAllowList and
StateDecoder the tests create is remembered, and their counters are summed at the end."""
import pytest

from firmware_iface import fault_injection, frame_filters, hil_messages, signing

_MADE: dict[str, list] = {"link": [], "bytes": [], "verifier": [], "allow": [], "state": []}
_CLASSES = {"link": fault_injection.FaultyLink, "bytes": fault_injection.ByteStreamFault,
            "verifier": signing.SignatureVerifier, "allow": frame_filters.SysidAllowList,
            "state": hil_messages.StateDecoder}


@pytest.fixture(autouse=True)
def _remember_instances(monkeypatch):
    """For the tests of this folder only: note every instance made, to sum its counters at the end."""
    for kind, cls in _CLASSES.items():
        hook = "__post_init__" if kind == "bytes" else "__init__"
        original = getattr(cls, hook)

        def remember(self, *args, _original=original, _kind=kind, **kwargs):
            _original(self, *args, **kwargs)
            _MADE[_kind].append(self)
        monkeypatch.setattr(cls, hook, remember)


def pytest_terminal_summary(terminalreporter):
    if not any(_MADE.values()):
        return
    packets = sum(c.packets for link in _MADE["link"] for c in link.faults.values())
    link_faults = {key: sum(getattr(c, key) for link in _MADE["link"] for c in link.faults.values())
                   for key in ("dropped", "corrupted", "duplicated", "reordered", "delayed")}
    byte_faults = {key: sum(getattr(c, key) for f in _MADE["bytes"] for c in f.counters.values())
                   for key in ("bytes_seen", "bytes_dropped", "bytes_corrupted", "bytes_duplicated")}
    refused_signing: dict = {}
    for v in _MADE["verifier"]:
        for reason, n in v.counters.refused.items():
            refused_signing[reason] = refused_signing.get(reason, 0) + n
    refused_sysid = sum(a.refused_total for a in _MADE["allow"])
    refused_state = sum(d.counters.rejected_total for d in _MADE["state"])
    write = terminalreporter.write_line
    write("")
    write("faults injected and inputs refused in this run:")
    write(f"  packets through FaultyLinks {packets}: " + ", ".join(f"{k} {v}" for k, v in link_faults.items()))
    write("  bytes through ByteStreamFaults "
          + ", ".join(f"{k.removeprefix('bytes_')} {v}" for k, v in byte_faults.items()))
    write("  frames refused by signing: " + (", ".join(f"{k} {v}" for k, v in sorted(refused_signing.items())) or "0"))
    write(f"  frames refused by the sysid allow-list: {refused_sysid}")
    write(f"  state samples refused by StateDecoder: {refused_state}")
