"""The DC-motor study of 001_920554ab7f6b80e6.txt §5: conventional vs one-side SMC (builder:
cell.py; registry entry: entry.py)."""
