"""Robot bridge: applies hand commands to a (simulated) Schunk SDH and publishes its state."""
