"""Per-frame kernels: coarse-grained fields, Fourier modes, S(k), coarsening lengths, regimes,
and the measurement windows (the defaults every stage measures over)."""
