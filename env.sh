# Source this file (bash or zsh) for a shell with the project's environment:
#     source env.sh
# It activates the venv, overlays the ros2_ws workspace and keeps DDS on this machine.
# `make setup` must have run once (make test / make demo do it too).
# To talk to nodes on other machines, after sourcing:
#     export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET; unset FASTRTPS_DEFAULT_PROFILES_FILE
# Ray (experiments run --ray) reports no usage statistics and its node stays on 127.0.0.1; for
# a Ray cluster of several machines, after sourcing:
#     export RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=1

if [ -n "${BASH_SOURCE:-}" ]; then _lff_root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
elif [ -n "${ZSH_VERSION:-}" ]; then _lff_root="$(cd "$(dirname "${(%):-%x}")" && pwd)"
else _lff_root="$(pwd)"; fi

if [ ! -f "$_lff_root/ros2_ws/install/setup.sh" ] || [ ! -x "$_lff_root/.venv/bin/python" ]; then
  echo "env.sh: the project is not set up yet; run 'make setup' in $_lff_root first" >&2
  unset _lff_root
  return 1 2>/dev/null || exit 1
fi

_lff_system_ros="${LFF_SYSTEM_ROS_SETUP:-/opt/ros/jazzy/setup.bash}"
if [ -f "$_lff_system_ros" ]; then
  # shellcheck disable=SC1090
  . "$_lff_system_ros"
fi
# shellcheck disable=SC1091
. "$_lff_root/.venv/bin/activate"
if [ ! -f "$_lff_system_ros" ]; then
  # The ROS wheels put their ament index into the venv prefix (see tools/bootstrap.py).
  case ":${AMENT_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;;
    *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;; esac
  case ":${CMAKE_PREFIX_PATH:-}:" in *":$VIRTUAL_ENV:"*) ;;
    *) export CMAKE_PREFIX_PATH="$VIRTUAL_ENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}" ;; esac
fi
if [ -n "${ZSH_VERSION:-}" ]; then . "$_lff_root/ros2_ws/install/setup.zsh"
else . "$_lff_root/ros2_ws/install/setup.bash"; fi

export RMW_IMPLEMENTATION=rmw_fastrtps_cpp
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export FASTRTPS_DEFAULT_PROFILES_FILE="$_lff_root/config/fastdds_localhost.xml"
export RAY_USAGE_STATS_ENABLED=0
# Ray otherwise turns a node address of 127.0.0.1 into the machine's network address.
export RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0
export LFF_ROOT="$_lff_root"
unset _lff_root _lff_system_ros
