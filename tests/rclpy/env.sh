# Source with the venv of tests/rclpy/setup.sh: what a process needs to use
# rclpy and the generated message packages (their typesupport libraries are
# dlopened from LD_LIBRARY_PATH; rclpy finds packages in AMENT_PREFIX_PATH).
#   . tests/rclpy/env.sh target/ros-jazzy
venv="$(cd "${1:?usage: . tests/rclpy/env.sh VENV}" && pwd)"
export AMENT_PREFIX_PATH="$venv"
export LD_LIBRARY_PATH="$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
export PATH="$venv/bin:$PATH"
export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
