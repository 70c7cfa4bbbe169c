"""Running many trials: the process pool or Dask, stopping, output files, progress."""
