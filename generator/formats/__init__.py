"""File formats of other tools, apart from the physics: one module a format (``svzerod``:
SimVascular's svZeroDSolver configuration)."""
