"""MPI driver of the freely cooling IHS gas: settings, initial states, runs, checkpoints.

    python -m driver run --out RUN --N 400 --phi 0.4 --alpha 0.85 --seed 1 --kappa 0.01 ...

Modules: settings (RunSettings: defaults, validation, derived t_c, dt), initial_state
(InitialState; periodic_neighbours, its cell list), rescaling (the rule names and the columns of
the plugin's fix ihs/rescale, which holds the clocks and rescales), scene (CoolingGasScene: the
LAMMPS instance of lammps_inputs/in.cooling_gas), run (CoolingRun: the lock, start or resume,
LAMMPS from stop to stop), run_files (RunFiles: timeseries.csv, frames.csv, the dumps; check_out),
run_record (RunRecord: run.json, and whether the folder's run is this command's), progress
(Progress: messages and progress lines), checkpoint (Checkpoint: restart + driver state, atomic),
run_lock (RunLock: one driver per folder), plugin (locating the plugin), rank0 (on_rank0: rank
0's result or error on every rank).
"""
