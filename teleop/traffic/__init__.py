"""What is on the wire: the live services with their figures (ps.py), decoded messages and rates
(spy.py), recording traffic to MCAP and playing it back (record.py, replay.py; ros2_topics.py
writes the ROS 2 profile), a real person's recording through the live pipeline with a report
(recording_replay.py) and the zenoh-cli decoder plugin (zenoh_cli_codec.py)."""
