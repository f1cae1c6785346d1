"""The sanding cell of 000_a0458bdf489b65e5.txt: KR6 guided through a force/torque sensor, door
panel on a movable stand, three RGB-D cameras + ICP (builder: cell.py; registry entry: entry.py)."""
