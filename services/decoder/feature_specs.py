"""The names of features.py's features and the specs that join them (``td+rms``), importing
nothing heavy so a command's parser can list them at once."""

from __future__ import annotations

GROUPS = {
    "td": ("mav", "zc", "ssc", "wl"),
    "tdpsd": ("m0", "m2", "m4", "sparsi", "irf", "wlf"),
}
WINDOWED = ("mav", "rms", "wl", "zc", "ssc", "var", "m0", "m2", "m4", "sparsi", "irf", "wlf")
FEATURE_SETS = ("envelope", *WINDOWED, *GROUPS)


def feature_names(spec: str) -> tuple[str, ...]:
    """``td+rms`` -> ("mav", "zc", "ssc", "wl", "rms"); ValueError naming unknown parts."""
    names: list[str] = []
    for part in filter(None, (p.strip().lower() for p in spec.split("+"))):
        if part in GROUPS:
            names += GROUPS[part]
        elif part in WINDOWED or part == "envelope":
            names.append(part)
        else:
            raise ValueError(f"feature {part!r} is not one of {', '.join(FEATURE_SETS)}")
    if not names:
        raise ValueError(f"no features in {spec!r} (use one of {', '.join(FEATURE_SETS)})")
    if "envelope" in names and len(names) > 1:
        raise ValueError("the envelope is a feature set of its own: do not combine it")
    return tuple(dict.fromkeys(names))
