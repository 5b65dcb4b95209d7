"""Finding the MJCF files: installed share directory first, the source tree as the fallback."""
from pathlib import Path

import ament_index_python.packages as ament_packages
import pytest

from lff_sim_bridge import assets

SOURCE = Path(__file__).resolve().parents[1] / "models"


def test_source_tree_serves_when_the_package_is_not_installed(monkeypatch):
    def not_installed(package):
        raise ament_packages.PackageNotFoundError(package)

    monkeypatch.setattr(ament_packages, "get_package_share_directory", not_installed)
    assert assets.model_dirs() == (SOURCE,)
    assert assets.model_path("ur5.xml") == SOURCE / "ur5.xml"


def test_installed_share_directory_comes_first(monkeypatch, tmp_path):
    share = tmp_path / "share" / "lff_sim_bridge"
    (share / "models").mkdir(parents=True)
    (share / "models" / "wam.xml").write_text("<mujoco/>")
    monkeypatch.setattr(ament_packages, "get_package_share_directory", lambda package: str(share))
    assert assets.model_dirs() == (share / "models", SOURCE)
    assert assets.model_path("wam.xml") == share / "models" / "wam.xml"
    # A file not (yet) installed is still found in the source tree, e.g. a new scene.
    assert assets.model_path("nao.xml") == SOURCE / "nao.xml"


def test_missing_file_names_the_directories_searched():
    with pytest.raises(ValueError, match=f"no MJCF file 'flipup_missing.xml' in .*{SOURCE}"):
        assets.model_path("flipup_missing.xml")
    with pytest.raises(ValueError, match="expected a bare file name in models/"):
        assets.model_path("models/wam.xml")
