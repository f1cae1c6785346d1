"""release_diagram: frees a finished diagram whose Python systems pydrake would keep forever.

With pydrake 1.51.1 a LeafSystem written in Python is never garbage collected once it is added to
a DiagramBuilder (Drake issues #23930, #24162): pydrake ties the builder, the diagram and every
system together through the `_pydrake_internal_ref_cycle_peers` set in each one's `__dict__`, and
C++ holds the Python system too, so the cycle has an edge Python's collector cannot see; an output
port's calculation callback (a bound method or a lambda over `self`) is a second such cycle
(fixed upstream after 1.51.1, drake#24852). Measured here: an empty LeafSystem built into a
Diagram is never freed; a campaign worker building one sanding cell per trial grew by about
0.1 GB per trial (its plant, scene graph, renderers, meshes and grids), 10 GB after 90 trials.

Clearing the `__dict__` of every Python system of the diagram (recursively through sub-diagrams)
drops the peers sets and everything the systems hold (meshes, models, caches, states of their
own); the ports' peers sets (a port connected in a DiagramBuilder is a peer of the builder) are
dropped too, so the diagram with its plant, scene graph and render engines is freed with the last Python
reference to it. What stays is each Python system's empty shell (a few kB; its output ports'
callbacks still refer to it from C++).

Only for a diagram that is finished: its systems cannot compute anything afterwards. Signals
must be copied out before (hrc_drake/outputs.py SignalRecorder.collect does).
"""

from __future__ import annotations

from pydrake.systems.framework import Diagram, System

#: the attribute pydrake keeps its reference-cycle peers in (pydrake/systems/_ref_cycle)
PEERS_ATTRIBUTE = "_pydrake_internal_ref_cycle_peers"


def release_diagram(diagram: Diagram) -> int:
    """Clears the Python state of every system of `diagram` and the diagram's peers set (see the
    module docstring); returns the number of Python systems cleared. The diagram must not be
    simulated or evaluated afterwards."""
    cleared = 0
    stack: list[System] = [diagram]
    while stack:
        system = stack.pop()
        if isinstance(system, Diagram):
            stack.extend(system.GetSystems())
        # a port connected in a DiagramBuilder is a peer of the builder (its own peers set)
        for port in [system.get_input_port(i) for i in range(system.num_input_ports())] + \
                [system.get_output_port(i) for i in range(system.num_output_ports())]:
            getattr(port, "__dict__", {}).pop(PEERS_ATTRIBUTE, None)
        attributes = getattr(system, "__dict__", None)
        if not attributes:
            continue
        if type(system).__module__.startswith("pydrake."):
            attributes.pop(PEERS_ATTRIBUTE, None)    # a Drake system: only pydrake's own link
        else:
            attributes.clear()                       # a system of this package (or a user's)
            cleared += 1
    return cleared
