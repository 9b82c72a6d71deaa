"""Peer controllers measured beside ours on the same model and task (optional extra ``peers``).

Nothing here is imported by the core package; each peer degrades to an explanation of why it
is unavailable when its optional dependencies are not installed.
"""

from __future__ import annotations

from compliant_walk.peers.tsid_peer import INSTALL_HINT, TsidBalancePeer, measure_peer_cost, peer_available

__all__ = ["INSTALL_HINT", "TsidBalancePeer", "measure_peer_cost", "peer_available"]
