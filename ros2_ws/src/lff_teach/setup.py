from glob import glob

from setuptools import find_packages, setup

PACKAGE = "lff_teach"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="LfF maintainers",
    maintainer_email="maintainers@lff-robotics.org",
    description="Demonstration recording, bags, skeleton mapping, demonstrators, bag player",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"device_teleop = {PACKAGE}.nodes.device_teleop:main",
            f"grasp_teleop = {PACKAGE}.nodes.grasp_teleop:main",
            f"teach = {PACKAGE}.nodes.teach:main",
            f"teach_ctl = {PACKAGE}.nodes.teach_ctl:main",
            f"demonstrator = {PACKAGE}.nodes.demonstrator:main",
            f"skeleton_demonstrator = {PACKAGE}.nodes.skeleton_demonstrator:main",
            f"bag_player = {PACKAGE}.nodes.bag_player:main",
            f"label_bag = {PACKAGE}.label_bag:main",
        ],
    },
)
