"""Starting services: the router (router.py), launch specs (spec.py) run host by host under a
supervisor that restarts what fails and stops every child on a signal (launch.py,
supervisor.py), and the helpers that start and stop child processes (processes.py)."""
