"""MPI driver of the freely cooling IHS gas: initial states, chunked rescaled runs, checkpoints.

    python -m driver run --out RUN --N 400 --phi 0.4 --alpha 0.85 --seed 1 --kappa 0.01 ...

Modules: settings (RunSettings: defaults, validation, derived t_c, dt), initial_state
(InitialState), rescaling (λ, real time, rescaling rules), scene (CoolingGasScene: the LAMMPS
instance of lammps_inputs/in.cooling_gas), run (CoolingRun: the loop and its files),
checkpoint (Checkpoint: restart + driver state, atomic), plugin (locating the pair style),
rank0 (on_rank0: rank 0's result or error on every rank).
"""
