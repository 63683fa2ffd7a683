"""hemospice: a vessel table turned into a SPICE circuit of the cardiovascular system.

Data flows one way (see docs/architecture.md):
    data files -> data.Model (SI, validated) -> compartments/heart -> circuit.Circuit
    -> netlist text -> run (ngspice) -> results.Waveforms (mmHg, ml/s) -> metrics -> plots
"""

__version__ = "0.1.0"
