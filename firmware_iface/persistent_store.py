"""The vehicle's persistent store: the last accepted mission (with its home) and parameters, across restarts.

    store = PersistentStore(Path("~/.local/state/auv-autopilot").expanduser())
    saved = store.load()               # StoredState | None (nothing stored yet); StoreError if corrupt
    store.save(StoredState(home, mission, params))

One file, DIR/store.json, so a reader sees either the old state or the new one, never a mix:
    {"format": "auv-autopilot-store", "version": 1, "sha256": <hex of the body's canonical JSON>,
     "body": {"home": {"lat_deg", "lon_deg", "alt_m"}, "mission_wpl": <QGC WPL 110 text> | null,
              "params": {NAME: value, ...}}}
Written atomically: a temporary file in DIR, flushed and fsync'ed, renamed over store.json, then the
directory fsync'ed (a power cut leaves the old file or the new one). Loading checks everything before
returning anything: JSON, format, version, checksum, home, mission (autopilot.mission_file rules) and every
parameter (ParamSet rules; a parameter missing from the file keeps its default, so a store written before a
parameter was added still loads). Any fault is a StoreError naming the file and what is wrong: a corrupt
store is refused whole, never half-loaded. Arming is never stored: the vehicle boots disarmed.
"""
from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

from autopilot.geo import GeoOrigin, make_origin
from autopilot.mission import Mission, MissionError
from autopilot.mission_file import format_qgc_wpl, parse_qgc_wpl
from autopilot.params import ParamError, ParamSet

STORE_FILE = "store.json"
FORMAT = "auv-autopilot-store"
VERSION = 1


class StoreError(ValueError):
    """The store cannot be read or written; the text names the file and the fault."""


@dataclass(frozen=True)
class StoredState:
    """What the store keeps: home (the NED origin), the last accepted mission (None: cleared) and params."""

    home: GeoOrigin
    mission: Mission | None
    params: ParamSet


def default_store_dir() -> Path:
    """$XDG_STATE_HOME/auv-autopilot, else ~/.local/state/auv-autopilot."""
    base = os.environ.get("XDG_STATE_HOME") or os.path.join(os.path.expanduser("~"), ".local", "state")
    return Path(base) / "auv-autopilot"


def _digest(body: dict) -> str:
    return hashlib.sha256(json.dumps(body, sort_keys=True, separators=(",", ":")).encode("utf-8")).hexdigest()


class PersistentStore:
    """See the module docstring."""

    def __init__(self, directory: Path) -> None:
        self.directory = Path(directory)
        self.path = self.directory / STORE_FILE
        self.saves = 0

    def load(self) -> StoredState | None:
        """The stored state, None when nothing was stored yet; StoreError when the store is corrupt."""
        try:
            text = self.path.read_text(encoding="utf-8")
        except FileNotFoundError:
            return None
        except (OSError, UnicodeDecodeError) as exc:
            raise StoreError(f"{self.path}: cannot read: {exc}") from exc
        try:
            doc = json.loads(text)
        except json.JSONDecodeError as exc:
            raise StoreError(f"{self.path}: corrupt (not JSON: {exc})") from exc
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise StoreError(f"{self.path}: corrupt (not an {FORMAT} file)")
        if doc.get("version") != VERSION:
            raise StoreError(f"{self.path}: version {doc.get('version')!r}, this autopilot reads version {VERSION}")
        body = doc.get("body")
        if not isinstance(body, dict) or doc.get("sha256") != _digest(body):
            raise StoreError(f"{self.path}: corrupt (checksum mismatch)")
        return self._decode(body)

    def _decode(self, body: dict) -> StoredState:
        try:
            h = body["home"]
            home = make_origin(float(h["lat_deg"]), float(h["lon_deg"]), float(h["alt_m"]))
            mission = None
            if body["mission_wpl"] is not None:
                parsed = parse_qgc_wpl(str(body["mission_wpl"]))
                mission = parsed.mission
                if (abs(parsed.home.lat_deg - home.lat_deg) > 1e-9 or abs(parsed.home.lon_deg - home.lon_deg) > 1e-9
                        or abs(parsed.home.alt_m - home.alt_m) > 1e-6):     # the text keeps 10 decimals of a degree
                    raise StoreError(f"{self.path}: corrupt (the mission's home is not the stored home)")
            params = ParamSet.default()
            values = body["params"]
            if not isinstance(values, dict):
                raise StoreError(f"{self.path}: corrupt (params is not an object)")
            for name, value in values.items():
                params = params.with_value(name, float(value))
        except StoreError:
            raise
        except (KeyError, TypeError, ValueError, MissionError, ParamError) as exc:
            raise StoreError(f"{self.path}: invalid content: {exc}") from exc
        return StoredState(home=home, mission=mission, params=params)

    def save(self, state: StoredState) -> None:
        """Write `state` atomically (module docstring); StoreError when the directory cannot be written."""
        body = {"home": {"lat_deg": state.home.lat_deg, "lon_deg": state.home.lon_deg, "alt_m": state.home.alt_m},
                "mission_wpl": None if state.mission is None else format_qgc_wpl(state.mission, state.home),
                "params": state.params.as_dict()}
        doc = {"format": FORMAT, "version": VERSION, "sha256": _digest(body), "body": body}
        tmp = self.path.with_name(f"{STORE_FILE}.tmp")
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(doc, indent=1) + "\n")
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, self.path)
            fd = os.open(self.directory, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        except OSError as exc:
            raise StoreError(f"{self.path}: cannot write: {exc.strerror or exc}") from exc
        self.saves += 1
