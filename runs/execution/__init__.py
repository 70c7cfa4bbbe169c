"""Running many trials: the process pool or Dask, stopping, progress."""
