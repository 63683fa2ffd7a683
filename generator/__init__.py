"""hemospice: a vessel table turned into a SPICE circuit of the cardiovascular system.

The Python API (docs/architecture.md has the layers):

    import generator as hs
    model = hs.Model.default()                      # or hs.Model.load("data/", convention=..., valve_set=...)
    stiff = model.with_vessel("thoracic_aorta", youngs_modulus_mpa=0.8).with_heart_rate(1.5)
    sol = hs.simulate(stiff)                        # periodic steady state
    sol.pressure_mmhg("asc_aorta"), sol.flow_ml_s("r_femoral"), sol.time_s
    sol.metrics.aorta_systolic_mmhg; sol.to_dataframe(); sol.plot(); sol.save("results")
    hs.compare(model, stiff); hs.sweep(model, "stenosis.r_int_carotid.area_reduction_percent", [0, 50, 70])
    hs.to_svzerod(model)                            # svZeroDSolver's configuration (docs/svzerod.md)
    hs.from_svzerod("case.json", tree="case_tree")  # back: a tree folder, its Model (Model.load("case_tree"))
    hs.explore("physiological")                     # the interactive page in a notebook (Panel; hemospice serve)

Names are imported on first use (PEP 562), so ``import generator`` costs nothing.
"""

from generator._version import __version__

_EXPORTS = {
    "Model": "generator.model.model",
    "Options": "generator.model.options",
    "Experiment": "generator.model.options",
    "Scenario": "generator.model.scenario",
    "load_scenario": ("generator.model.scenario", "load"),
    "simulate": "generator.simulation.solution",
    "Solution": "generator.simulation.solution",
    "Metrics": "generator.simulation.solution",
    "to_svzerod": ("generator.formats.svzerod", "export"),
    "from_svzerod": ("generator.formats.svzerod_tree", "import_tree"),
    "compare": "generator.studies.compare",
    "compare_scenario": "generator.studies.compare",
    "Comparison": "generator.studies.compare",
    "sweep": "generator.studies.compare",
    "Sweep": "generator.studies.compare",
    "cohort": ("generator.studies.cohort", "run"),
    "load_cohort": ("generator.studies.cohort", "load"),
    "sensitivity": ("generator.studies.sensitivity", "run"),
    "LocalExecutor": "generator.run.executor",
    "DaskExecutor": "generator.run.executor",
    "explore": ("generator.app", "explorer"),  # the interactive page as a Panel layout (pip install 'hemospice[serve]')
    "HemospiceError": "generator.errors",
    "InputError": "generator.errors",
    "SimulationError": "generator.errors",
    "CircuitError": "generator.errors",
    "Problem": "generator.errors",
}
__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'generator' has no attribute {name!r}")
    import importlib

    target = _EXPORTS[name]
    module, attr = target if isinstance(target, tuple) else (target, name)
    value = getattr(importlib.import_module(module), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted(__all__)
