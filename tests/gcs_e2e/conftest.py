"""The end-to-end ground-station tests reuse the pymavlink ground station of tests/gcs (mav_client)."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "gcs"))
