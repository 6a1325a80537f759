"""MkDocs hook: the picture of the services and the keys between them, generated from the code
at every build (so it cannot drift from it). Each service's publishers and subscriptions are
read from its modules' ``rt.publisher(rt.keys.NAME, Schema)`` and ``rt.subscribe(rt.keys.NAME,
Schema, ...)`` calls; the page marker ``<!-- services-and-keys -->`` becomes a Mermaid chart
with an arrow per key from each service that publishes it to each one that subscribes."""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SERVICES = ("emg_source", "decoder", "mapper", "robot_bridge")
MARKER = "<!-- services-and-keys -->"


def _key_of(node: ast.expr) -> str | None:
    """``rt.keys.emg`` -> emg; ``rt.keys.status("decoder")`` -> status/decoder."""
    if (
        isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Attribute)
        and node.value.attr == "keys"
    ):
        return node.attr
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute):
        inner = _key_of(node.func)
        if inner and node.args and isinstance(node.args[0], ast.Constant):
            return f"{inner}/{node.args[0].value}"
    return None


def wiring(root: Path = ROOT) -> dict[str, dict[str, set[tuple[str, str]]]]:
    """service -> {"publishes": {(key, schema)}, "subscribes": {(key, schema)}}."""
    found: dict[str, dict[str, set[tuple[str, str]]]] = {
        s: {"publishes": set(), "subscribes": set()} for s in SERVICES
    }
    for service in SERVICES:
        for path in sorted((root / "services" / service).rglob("*.py")):
            for call in ast.walk(ast.parse(path.read_text())):
                if not (isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute)):
                    continue
                kind = {"publisher": "publishes", "subscribe": "subscribes"}.get(call.func.attr)
                if kind is None or len(call.args) < 2:
                    continue
                key, schema = _key_of(call.args[0]), call.args[1]
                if key and isinstance(schema, ast.Name):
                    found[service][kind].add((key, schema.id))
    return found


def mermaid(found: dict[str, dict[str, set[tuple[str, str]]]]) -> str:
    """A Mermaid flowchart: an arrow per key from its publishers to its subscribers. A service's
    ``status/<service>`` comes from its runtime's heartbeat; a key no service publishes, or
    none subscribes to, goes from or to the teleop tools (collect, calibrate, experiment...)."""
    publishers: dict[tuple[str, str], set[str]] = defaultdict(set)
    subscribers: dict[tuple[str, str], set[str]] = defaultdict(set)
    for service, sides in found.items():
        for key in sides["publishes"]:
            publishers[key].add(service)
        for key in sides["subscribes"]:
            subscribers[key].add(service)
            if key[0].startswith("status/"):
                publishers[key].add(key[0].split("/", 1)[1])
    lines = ["```mermaid", "flowchart LR"]
    lines += [f"    {service}[{service}]" for service in SERVICES]
    lines.append("    tools([teleop tools])")
    for key in sorted(set(publishers) | set(subscribers)):
        label = f"{key[0]}: {key[1]}"
        for source in sorted(publishers.get(key) or {"tools"}):
            for sink in sorted(subscribers.get(key) or {"tools"}):
                if source != sink:
                    lines.append(f'    {source} -- "{label}" --> {sink}')
    lines.append("```")
    return "\n".join(lines)


def on_page_markdown(markdown: str, page, config, files) -> str:  # noqa: ARG001 (MkDocs' hook)
    if MARKER not in markdown:
        return markdown
    return markdown.replace(MARKER, mermaid(wiring()))
