"""The human operator: the scripted hand on the tool (and its parameters)."""
