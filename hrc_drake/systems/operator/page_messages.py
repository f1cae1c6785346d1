"""The messages a Meshcat page sends to Drake's Meshcat (button clicks, slider moves, gamepad
states), packed as the page packs them (MessagePack), to inject into a Meshcat as if a person had
used the page: scripted sessions and the tests of the live operator systems
(meshcat_hand.py, meshcat_teleop.py, hrc_drake/cells/common/live_session.py).
"""

from __future__ import annotations

import struct
from typing import Any

from pydrake.geometry import Meshcat


def pack(obj: Any) -> bytes:
    """A minimal MessagePack encoder (maps, strings, arrays, ints, floats, bools, None)."""
    if obj is None:
        return b"\xc0"
    if isinstance(obj, bool):
        return b"\xc3" if obj else b"\xc2"
    if isinstance(obj, int):
        return struct.pack(">Bq", 0xD3, obj)
    if isinstance(obj, float):
        return struct.pack(">Bd", 0xCB, obj)
    if isinstance(obj, str):
        b = obj.encode()
        return struct.pack(">BI", 0xDB, len(b)) + b
    if isinstance(obj, (list, tuple)):
        return struct.pack(">BI", 0xDD, len(obj)) + b"".join(pack(x) for x in obj)
    if isinstance(obj, dict):
        return struct.pack(">BI", 0xDF, len(obj)) + b"".join(pack(k) + pack(v) for k, v in obj.items())
    raise TypeError(f"cannot pack {type(obj).__name__}")


def click(meshcat: Meshcat, label: str, times: int = 1) -> None:
    """The page's button `label` clicked (or its key pressed) `times` times."""
    for _ in range(times):
        meshcat._InjectWebsocketMessage(message=pack({"type": "button", "name": label}))


def move_slider(meshcat: Meshcat, name: str, value: float) -> None:
    meshcat._InjectWebsocketMessage(message=pack({"type": "slider", "name": name, "value": float(value)}))


def gamepad(meshcat: Meshcat, axes, button_values=(), index: int = 0) -> None:
    """A gamepad state (standard mapping) as the page reports it."""
    meshcat._InjectWebsocketMessage(message=pack({"type": "gamepad", "name": "", "gamepad": {
        "index": index, "button_values": [float(v) for v in button_values], "axes": [float(a) for a in axes]}}))
