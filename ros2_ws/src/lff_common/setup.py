from setuptools import find_packages, setup

PACKAGE = "lff_common"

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
    description="Bag store, validation, parameter tables, interfaces and ROS helpers",
    license="Apache-2.0",
)
