"""Decoder: EMG (or glove) frames -> a point psi of the teleoperation subspace per frame, by one
of the methods in ``methods/``. Here: the service (service.py) and its nodes (node.py), the
filters, features and learning blocks the methods share, the compiled live step, the band's
donning watch and recalibration, and `teleop train` (train.py, its parser in train_args.py).
Imports ``common`` only, never another service; ``methods/`` imports this folder's blocks."""
