"""The layout the packages keep: the dependency order, ROS-free libraries, thin nodes, and
package.xml files that declare exactly what the code imports (read from the sources' imports)."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "ros2_ws" / "src"
#: Each package and the lff packages it may import: the dependency order
#: lff_experiments -> lff_learner | lff_teach -> lff_sim_bridge -> lff_common -> lff_msgs.
ALLOWED = {
    "lff_experiments": {"lff_learner", "lff_teach", "lff_sim_bridge", "lff_common",
                        "lff_msgs"},
    "lff_common": {"lff_msgs"},
    "lff_sim_bridge": {"lff_common", "lff_msgs"},
    "lff_teach": {"lff_sim_bridge", "lff_common", "lff_msgs"},
    "lff_learner": {"lff_sim_bridge", "lff_common", "lff_msgs"},
}
#: Python modules that are ROS packages (declared in package.xml as themselves).
ROS_PACKAGES = {"rclpy", "rcl_interfaces", "sensor_msgs", "std_msgs", "std_srvs",
                "rosgraph_msgs", "action_msgs", "unique_identifier_msgs", "builtin_interfaces",
                "geometry_msgs", "ament_index_python", *ALLOWED, "lff_msgs"}


def modules(package, folder=None):
    """(path, imported top-level module names, imported dotted names) of a package's code (or
    of its ``folder``, e.g. "test")."""
    for path in sorted((SRC / package / (folder or package)).rglob("*.py")):
        tree = ast.parse(path.read_text(), str(path))
        dotted = set()
        for node in ast.walk(tree):
            # a package whose installed files are read (lff_msgs' .msg files) is a dependency
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(
                    node.func, "attr", "")) == "get_package_share_directory" and node.args \
                    and isinstance(node.args[0], ast.Constant):
                dotted.add(node.args[0].value)
            if isinstance(node, ast.Import):
                dotted |= {alias.name for alias in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                dotted.add(node.module)
        yield path, {name.split(".")[0] for name in dotted}, dotted


def declared(package):
    text = (SRC / package / "package.xml").read_text()
    return set(re.findall(r"<exec_depend>([\w]+)</exec_depend>", text))


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_no_package_imports_one_above_it_or_a_sibling(package):
    wrong = {f"{path.relative_to(SRC)}: {name}" for path, tops, _ in modules(package)
             for name in tops if name.startswith("lff_") and name != package
             and name not in ALLOWED[package]}
    assert not wrong, f"imports against the dependency order: {sorted(wrong)}"


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_unit_tests_keep_the_dependency_order_too(package):
    wrong = {f"{path.relative_to(SRC)}: {name}" for path, tops, _ in modules(package, "test")
             for name in tops if name.startswith("lff_") and name != package
             and name not in ALLOWED[package]}
    assert not wrong, f"imports against the dependency order: {sorted(wrong)}"


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_package_xml_declares_exactly_the_ros_packages_the_code_imports(package):
    imported = set().union(*(tops for _, tops, _ in modules(package))) & ROS_PACKAGES
    imported.discard(package)
    assert declared(package) & ROS_PACKAGES == imported


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_libraries_are_ros_free_and_nodes_import_no_other_node_module(package):
    for path, tops, dotted in modules(package):
        parts = path.relative_to(SRC / package / package).parts
        if parts[0] == "nodes":
            others = {d for d in dotted if ".nodes" in d}
            assert not others, f"{path.relative_to(SRC)} imports node modules {others}"
        elif parts[0] != "ros":
            assert "rclpy" not in tops, f"{path.relative_to(SRC)} imports rclpy"


def test_benchmarks_and_tools_import_no_node_module():
    for path in sorted([*(ROOT / "bench").glob("*.py"), *(ROOT / "tools").glob("*.py")]):
        tree = ast.parse(path.read_text())
        names = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        names |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert not {n for n in names if ".nodes" in n}, path.name
