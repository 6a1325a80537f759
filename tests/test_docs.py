"""The documentation stays true to the code: the services-and-keys chart of docs/ is drawn from
the services' own publishers and subscriptions, and the README's links reach files that exist
(the site itself is built strictly by `make docs`, part of make test)."""

import importlib.util
import re

from tests.conftest import ROOT


def chart_hook():
    spec = importlib.util.spec_from_file_location(
        "services_and_keys", ROOT / "docs" / "hooks" / "services_and_keys.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_chart_draws_the_pipeline_from_the_code():
    hook = chart_hook()
    chart = hook.mermaid(hook.wiring())
    for edge in (
        'emg_source -- "emg: EmgFrame" --> decoder',
        'decoder -- "subspace: SubspacePoint" --> mapper',
        'mapper -- "command: HandCommand" --> robot_bridge',
        'robot_bridge -- "state: RobotState" --> decoder',
        'emg_source -- "tracker: TrackerPose" --> mapper',
    ):
        assert edge in chart, chart
    page = "before\n" + hook.MARKER + "\nafter"
    assert "flowchart LR" in hook.on_page_markdown(page, None, None, None)


def test_the_readme_links_reach_files():
    text = (ROOT / "README.md").read_text()
    links = re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text)
    local = [link for link in links if not link.startswith(("http://", "https://"))]
    assert local, "the README links the docs"
    missing = [link for link in local if not (ROOT / link).exists()]
    assert not missing, missing
