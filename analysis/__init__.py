"""Post-processing of IHS runs: reading, fields, Fourier modes, fits, theory, figures."""
