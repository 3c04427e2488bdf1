"""The physics base of the project: units, input checks and the hard-disk gas formulas that the
simulations use (box size, Enskog collision frequency, contact value, Haff's γ0, thermal speed).

Imported by the driver, the analysis and the benchmarks; it imports nothing of theirs. The
theory proper (transport coefficients, linear stability, the Landau–Ginzburg state) stays in
analysis/models/theory.py, which builds on this package. An edit here reruns the simulations in the
pipeline (workflow/rules/simulate.smk tracks these files); an edit to analysis/models/theory.py does not.

    physics.units   σ = m = T0 = 1, d = 2
    physics.checks  the allowed ranges of d, α, φ and positive quantities (ValueError naming them)
    physics.gas     number density, box length, k0, γ0, χ, ω (Enskog), v̄0, l0
    physics.contracts  the formats that cross the driver/analysis/tests boundary: table
                    columns, dump names, JSON numbers (NaN <-> null), atomic writes, the
                    (positions, L) normaliser, the units re-exported
"""
