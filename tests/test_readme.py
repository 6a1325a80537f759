"""The README's key table is the one list of keys and messages: it names every topic that
common/keys.py builds, and each message's fields as common/messages.py defines them."""

import re
from pathlib import Path

import common.messages as messages
from common.keys import TOPICS

README = Path(__file__).resolve().parent.parent / "README.md"


def key_table() -> dict[str, tuple[str, str]]:
    """key leaf (emg, status, alive...) -> (schema, fields text) of the README's table."""
    rows = {}
    for line in README.read_text().splitlines():
        m = re.match(r"^\| `teleop/rig0/([a-z_]+)[^`]*` \| ([^|]+) \| (.+) \|$", line)
        if m:
            rows[m.group(1)] = (m.group(2).strip(), m.group(3))
    return rows


def test_every_key_is_in_the_readme_with_its_message_and_fields():
    rows = key_table()
    assert set(TOPICS) | {"status", "alive", "takeover"} <= set(rows), sorted(rows)
    for leaf, (schema, fields) in rows.items():
        model = getattr(messages, schema, None)
        if model is None:
            assert leaf in ("alive", "takeover"), f"{leaf}: no message {schema!r}"
            continue
        missing = [name for name in model.model_fields if not re.search(rf"\b{name}\b", fields)]
        assert not missing, f"README's {leaf} row lacks {schema} fields {missing}"


def test_the_readme_stays_a_guide():
    """At most ~300 lines: the details live in docs/ (mkdocs.yml, built by make docs)."""
    assert len(README.read_text().splitlines()) <= 300
