"""One LeafSystem per priority level of a paper, each on levels/base.py PriorityLevel."""
