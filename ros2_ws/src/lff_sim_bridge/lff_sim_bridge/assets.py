"""Where the MJCF data files (robot models and task scenes) are found.

The installed share directory (``share/lff_sim_bridge/models`` of the colcon workspace) comes
first; the source tree next to this package is the fallback, so the library and its unit tests
work from a checkout without a rebuild, and a scene added since the last build is still found.
"""
from __future__ import annotations

from pathlib import Path

PACKAGE = "lff_sim_bridge"
SOURCE_MODELS = Path(__file__).resolve().parent.parent / "models"


def model_dirs() -> tuple[Path, ...]:
    """The directories searched for MJCF files, in order.

    Returns
    -------
    tuple of Path
        ``<share>/lff_sim_bridge/models`` when the package is installed (ament index), then the
        source tree's ``models/``.
    """
    dirs = []
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory(PACKAGE)) / "models")
    except (ImportError, LookupError):
        # Not installed (or no ament_index_python): the source tree alone.
        pass
    if SOURCE_MODELS not in dirs:
        dirs.append(SOURCE_MODELS)
    return tuple(dirs)


def model_path(file_name: str | Path) -> Path:
    """The path of an MJCF file by name, e.g. ``"wam.xml"``.

    Parameters
    ----------
    file_name : str or Path
        A file name in ``models/``; an absolute path is returned as it is (it must exist).

    Returns
    -------
    Path
        The first existing match in :func:`model_dirs`.

    Raises
    ------
    ValueError
        When no such file exists.
    """
    path = Path(file_name)
    if path.is_absolute():
        if path.is_file():
            return path
        raise ValueError(f"file_name: no MJCF file at {path}")
    if len(path.parts) != 1:
        raise ValueError(f"file_name: expected a bare file name in models/, got {file_name!r}")
    for directory in model_dirs():
        candidate = directory / path
        if candidate.is_file():
            return candidate
    searched = ", ".join(str(d) for d in model_dirs())
    raise ValueError(f"file_name: no MJCF file {file_name!r} in {searched}")
