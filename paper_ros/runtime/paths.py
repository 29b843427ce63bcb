"""Where the package's data files are: the source tree or the ament share dir."""
from __future__ import annotations

from pathlib import Path

_SOURCE_ROOT = Path(__file__).resolve().parents[2]   # the checkout: runtime/ → paper_ros/ → root


def data_dir(kind: str) -> Path:
    """'config', 'config/scenarios' or 'bags' of this install."""
    src = _SOURCE_ROOT / kind
    if src.is_dir():
        return src
    try:
        from ament_index_python.packages import get_package_share_directory

        return Path(get_package_share_directory("paper_ros")) / kind
    except Exception:
        return src


def scenario_path(name_or_path: str) -> Path:
    """A scenario by file path, or by name in config/scenarios/."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return data_dir("config/scenarios") / f"{name_or_path}.yaml"
