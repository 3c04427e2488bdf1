"""What runs or aggregates: a run's analysis, the sweep, the viscosity, the convergence grid, the
stiff limit. Each writes a stored result that the presentation layer reads."""
