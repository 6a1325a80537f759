"""The `teleop` command: run services, the router, tools and the demo."""
