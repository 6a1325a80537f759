"""The live view in Foxglove (view.py): our messages as Foxglove topics (topics.py), the hand's
links by forward kinematics and the scene (hand.py, scene.py), and a still drawn headless when
the view stops (snapshot.py)."""
