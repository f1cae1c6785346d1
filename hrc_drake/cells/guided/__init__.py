"""The guided surface-treatment cell of 001_920554ab7f6b80e6.txt §7: Sawyer, two Nano25 F/T sensors, T handle, cylinder tool, plate on a table or held above it."""
