"""Contracts shared by every service: key space, messages, codec, sessions, runtime, hands."""
