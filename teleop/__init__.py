"""The `teleop` command (cli.py) and its tools, in rooms by concern: ``launch/`` (the router,
launch specs, the supervisor and its child processes), ``traffic/`` (what is on the wire: ps,
spy, record, replay, the ROS 2 recording profile, the zenoh-cli plugin), ``view/`` (the live
Foxglove view and its snapshot), ``capture/`` (prompting a person: a training session, a glove
calibration), ``evaluation/`` (offline scores: Table II, sessions put on again, the variance
check), ``study/`` (the pick-and-place study) and ``demo/``. Beside them: in_process.py, the
four services' nodes in one process (the demo's and the study's), run_report.py, what a run did
(summary and timeline), cluster.py, the Dask executor of `--cluster` (the study's sessions,
evaluate's subjects), and the small `methods` and `hands` commands. Teleop imports ``common``
and the services; nothing imports teleop back; a command's module is named for its command."""
