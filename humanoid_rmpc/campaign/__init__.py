"""Robustness campaigns: many runs of one base scenario, each with some fields overridden.

The modules read as the pipeline of ``humanoid-rmpc campaign FILE --out DIR``: ``spec`` (the
campaign file, validated) → ``grid`` (the list of runs: grid axes × random draws, each run a
validated scenario) → ``execute`` (one run on a worker: scenario → setup → run → row; retries)
→ ``pool`` (a local process pool) or ``cluster`` (a Dask cluster) → ``store`` (one file per
finished run, consolidated into a Parquet table) → ``report`` (the summary JSON, the empirical
f_max) → ``figure`` (survival rate against push magnitude and impulse). ``driver`` ties them
together.
"""
