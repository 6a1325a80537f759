"""The pipeline's services; each one runs alone as `python -m services.<name>` (`teleop run
<name>`). A service imports ``common`` and its own folder, never another service."""
