from glob import glob

from setuptools import find_packages, setup

PACKAGE = "lff_sim_bridge"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/models", glob("models/*.xml")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="LfF maintainers",
    maintainer_email="maintainers@lff-robotics.org",
    description="MuJoCo robot models, task scenes and the sim bridge node",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"sim = {PACKAGE}.nodes.sim:main",
        ],
    },
)
