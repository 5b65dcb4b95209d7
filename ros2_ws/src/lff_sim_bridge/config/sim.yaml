# Default parameters of the sim bridge node (ros2 run lff_sim_bridge sim), the values it
# declares without this file. Copy and edit, then:
#   ros2 run lff_sim_bridge sim --ros-args --params-file my_sim.yaml
# An empty list means "the default" (see each entry); -p NAME:=VALUE overrides one value.
sim_bridge:
  ros__parameters:
    robot: wam                      # wam | ur5 | baxter | nao
    task: flipup                    # a registered task name; "" for the robot alone
    mode: lockstep                  # lockstep (one control period per command) | realtime
    rate: 500.0                     # control rate [Hz]
    timestep: 0.002                 # MuJoCo timestep [s]; 1/rate a whole multiple of it
    controlled_joints: []           # command order; []: the task's (no task: every servo)
    command_topic: /velocity_controller/commands   # std_msgs/Float64MultiArray [rad/s]
    seed: 0                         # seed of the trials' randomness (int >= 0)
    initial_position: []            # controlled joints' start [rad]; []: the task's / home
    teach_joints: []                # passive, gravity compensated, moved by ~/guide [N m]
    publish_clock: true             # /clock at every control period
    lockstep_timeout: 0.2           # [s] wall time without a command: re-publish / free run
    gravity_compensation: true      # compensate the robot's weight in its motors
    viewer: false                   # MuJoCo's viewer (needs a display)
