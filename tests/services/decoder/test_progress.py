"""A long fit's progress: a tqdm bar on a terminal, lines with an ETA in a log."""

from services.decoder.progress import Steps


def test_lines_in_a_log_and_a_bar_on_a_terminal(capsys):
    lines: list[str] = []
    steps = Steps("trees", 4, lines.append, every_s=1e9, bar=False)
    for _ in range(4):
        steps.tick()
    assert len(lines) == 1 and lines[0].startswith("trees: 4/4,")

    shown: list[str] = []
    steps = Steps("kernel ridge search", 3, shown.append, bar=True)
    steps.add(1)
    for _ in range(4):
        steps.tick()
    err = capsys.readouterr().err
    assert "kernel ridge search: 100%" in err and "4/4" in err
    assert shown == []  # the bar says it; no lines besides
