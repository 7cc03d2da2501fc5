"""Observables of runs, simulated or measured: cycles, envelopes, dent profiles, compression."""
