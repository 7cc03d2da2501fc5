"""Run directories: HDF5 time series, summary.json, snapshots, report."""
