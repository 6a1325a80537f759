"""The decoding methods, one module each: its card, its estimator, its streaming step and its
artifact. ``base`` holds the contract they share (docs/architecture.md, "Methods"), and
``envelope_stepper`` the streaming decoder of the EMG methods (filter or features, then the
method's model on each frame)."""
