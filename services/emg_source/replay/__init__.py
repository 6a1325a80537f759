"""A recording (MCAP, CSV, NinaPro) played back as if it were an armband, at its rate or
faster (source.py). Imports ``common`` only."""
