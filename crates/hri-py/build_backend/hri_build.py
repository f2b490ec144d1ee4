"""The package's build backend: maturin's, with the Rust build out of the source tree.

`pip install ./crates/hri-py` builds in place, and maturin's cargo would write its target
directory (hundreds of MB) into the package's sources. This in-tree backend (PEP 517
`backend-path`) points cargo at a per-user cache directory instead, unless the caller chose one
(`CARGO_TARGET_DIR`): `$XDG_CACHE_HOME/hri-impedance/target`, or `~/.cache/hri-impedance/target`.
A second install reuses it (seconds when only the package changed); deleting it costs one full
build. Everything else is maturin's own hooks, unchanged.
"""

import os

from maturin import (
    build_editable,
    build_sdist,
    build_wheel,
    get_requires_for_build_editable,
    get_requires_for_build_sdist,
    get_requires_for_build_wheel,
    prepare_metadata_for_build_editable,
    prepare_metadata_for_build_wheel,
)

__all__ = [
    "build_editable",
    "build_sdist",
    "build_wheel",
    "get_requires_for_build_editable",
    "get_requires_for_build_sdist",
    "get_requires_for_build_wheel",
    "prepare_metadata_for_build_editable",
    "prepare_metadata_for_build_wheel",
]


def _cache_target() -> str:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "hri-impedance", "target")


os.environ.setdefault("CARGO_TARGET_DIR", _cache_target())
