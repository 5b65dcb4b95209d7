from setuptools import find_packages, setup

PACKAGE = "lff_experiments"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="LfF maintainers",
    maintainer_email="maintainers@lff-robotics.org",
    description="Experiment runner: seeded job sweeps on a local pool or Ray, tables, figures",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            f"experiments = {PACKAGE}.cli:main",
        ],
    },
)
