from glob import glob

from setuptools import find_packages, setup

PACKAGE = "lff_learner"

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
    description="Learning from failed demonstrations: GMM, GMR, DMM, learner and trial manager",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"learner = {PACKAGE}.nodes.learner:main",
            f"trial_manager = {PACKAGE}.nodes.trial_manager:main",
            f"label = {PACKAGE}.nodes.label:main",
            f"demo = {PACKAGE}.nodes.demo:main",
            f"pets = {PACKAGE}.nodes.pets:main",
            f"grasp_policy = {PACKAGE}.nodes.grasp_policy:main",
        ],
    },
)
