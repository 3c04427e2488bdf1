"""Models of the gas: the zeroth-order theory, transport coefficients, the shear-flow rheology,
the 1D hydrodynamics."""
