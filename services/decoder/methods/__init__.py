"""The decoding methods, one module each: its card, its estimator, its streaming step and its
artifact. ``base`` holds the contract they share (docs/architecture.md, "Methods")."""
