"""Launch specs: which host runs which services, with which options and zenoh endpoints. Pure.

A spec is a TOML file (examples in deploy/launch/):

    rig = "rig0"                       # default rig and key prefix of every service
    prefix = "teleop"
    connect = ["tcp/192.0.2.10:7447"]  # where services connect (client mode, the router)

    [hosts.compute]
    connect = ["tcp/127.0.0.1:7447"]   # optional: this host's own endpoints

    [[hosts.compute.services]]
    service = "router"                 # `teleop router`
    listen = ["tcp/0.0.0.0:7447"]

    [[hosts.compute.services]]
    service = "decoder"                # `teleop run decoder`
    args = ["--method", "hybrid", "--model", "model.npz"]
    restart = "on-failure"             # or "always", "never"

Each service runs as ``teleop run <service> --connect ... --rig ... --prefix ... <args>``;
``config`` instead of ``connect`` passes a zenoh config file.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from common.keys import KeySpace

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class LaunchSpecError(ValueError):
    """A launch spec that cannot be used; the message says why."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class ServiceSpec(_Strict):
    service: Literal["emg_source", "decoder", "mapper", "robot_bridge", "router"]
    name: str | None = Field(None, description="label in the logs (default: the service)")
    args: list[str] = Field(default_factory=list, description="options of the service")
    listen: list[str] = Field(default_factory=list, description="router: endpoints to listen on")
    rig: str | None = None
    restart: Literal["on-failure", "always", "never"] = "on-failure"

    @property
    def label(self) -> str:
        return self.name or self.service


class HostSpec(_Strict):
    address: str | None = Field(None, description="for people: where the host is")
    connect: list[str] | None = None
    config: str | None = Field(None, description="zenoh config file for this host's services")
    services: list[ServiceSpec] = Field(default_factory=list)


class LaunchSpec(_Strict):
    description: str = ""
    rig: str = "rig0"
    prefix: str = "teleop"
    connect: list[str] = Field(default_factory=lambda: ["tcp/127.0.0.1:7447"])
    max_restarts: int = Field(5, ge=0, description="restarts of one service before giving up")
    restart_delay_s: float = Field(
        0.5, ge=0.0, description="first restart delay, s; doubles per failure in a row"
    )
    max_restart_delay_s: float = Field(8.0, ge=0.0, description="longest restart delay, s")
    hosts: dict[str, HostSpec]

    @field_validator("hosts")
    @classmethod
    def _some_hosts(cls, hosts: dict[str, HostSpec]) -> dict[str, HostSpec]:
        if not hosts:
            raise ValueError("the spec names no hosts")
        return hosts


def one_machine(
    endpoint: str,
    services: list[ServiceSpec],
    rig: str = "rig0",
    prefix: str = "teleop",
    router: bool = True,
) -> LaunchSpec:
    """A spec of ``services`` on this machine, all connecting to ``endpoint`` (a router on it
    first when ``router``): what `teleop demo` and `teleop experiment` run."""
    first = [ServiceSpec(service="router", listen=[endpoint], restart="never")] if router else []
    return LaunchSpec(
        description="generated for this machine",
        rig=rig,
        prefix=prefix,
        connect=[endpoint],
        max_restarts=0,
        hosts={"local": HostSpec(services=first + services)},
    )


def load_spec(path: str | Path) -> LaunchSpec:
    path = Path(path)
    if not path.is_file():
        raise LaunchSpecError(f"launch spec {path} does not exist")
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise LaunchSpecError(f"launch spec {path} is not valid TOML: {exc}") from exc
    try:
        spec = LaunchSpec.model_validate(data)
    except ValidationError as exc:
        problems = "; ".join(
            f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in exc.errors()
        )
        raise LaunchSpecError(f"launch spec {path}: {problems}") from exc
    for host, h in spec.hosts.items():
        for s in h.services:
            try:
                KeySpace(spec.prefix, s.rig or spec.rig)
            except ValueError as exc:
                raise LaunchSpecError(f"launch spec {path}, host {host}: {exc}") from exc
        labels = [s.label for s in h.services]
        if len(set(labels)) != len(labels):
            raise LaunchSpecError(
                f"launch spec {path}, host {host}: two services share a name; give them name = "
            )
    return spec


def service_args(spec: LaunchSpec, host: str, s: ServiceSpec) -> list[str]:
    """The arguments after ``teleop`` that start service ``s`` of ``host``."""
    h = spec.hosts[host]
    zenoh_args = ["--config", h.config] if h.config else []
    if s.service == "router":
        listen = [a for e in s.listen for a in ("--listen", e)]
        return ["router", *zenoh_args, *listen, *s.args]
    if not h.config:
        zenoh_args = [a for e in (h.connect or spec.connect) for a in ("--connect", e)]
    keys = ["--rig", s.rig or spec.rig, "--prefix", spec.prefix]
    return ["run", s.service, *zenoh_args, *keys, *s.args]


def plan(spec: LaunchSpec, host: str | None = None) -> list[tuple[str, ServiceSpec, list[str]]]:
    """(host, service, teleop args) of every service to start: all hosts, or one. Routers first."""
    if host is not None and host not in spec.hosts:
        raise LaunchSpecError(f"host {host!r} is not in the spec: {', '.join(spec.hosts)}")
    hosts = [host] if host else list(spec.hosts)
    items = [(h, s, service_args(spec, h, s)) for h in hosts for s in spec.hosts[h].services]
    return sorted(items, key=lambda item: item[1].service != "router")
