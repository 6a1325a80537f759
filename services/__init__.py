"""The pipeline's services; each one runs alone as `python -m services.<name>`."""
