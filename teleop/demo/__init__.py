"""`teleop demo`: the whole pipeline on this machine from a synthetic training session to a
live grasp (demo.py, its parser in demo_args.py), reported by teleop/run_report.py."""
