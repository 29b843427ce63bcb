"""The simulators bench/peers.py compares, behind one small interface (common.Simulator)."""
