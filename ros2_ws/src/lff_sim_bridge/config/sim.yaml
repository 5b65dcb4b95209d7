# Parameters of `ros2 run lff_sim_bridge sim` (node sim_bridge), at their
# defaults. Generated from the node's parameter table by tools/param_files.py.
#   ros2 run lff_sim_bridge sim --ros-args --params-file $(ros2 pkg prefix lff_sim_bridge)/share/lff_sim_bridge/config/sim.yaml
# An empty list means "the default" that the description gives.
/**:
  ros__parameters:
    # robot model (one of: wam, ur5, baxter, nao, putter)
    robot: wam
    # task scene (a registered task name); empty: the robot's default (wam flipup, nao nao_basket,
    # putter golf_wavy, the others none); none: the robot alone
    task: ""
    # lockstep (one control period per command) | realtime (steps at wall-clock rate with the latest
    # command) (one of: lockstep, realtime)
    mode: lockstep
    # control rate: one command / one /joint_states per period [Hz]
    rate: 500.0
    # MuJoCo timestep; 1/rate must be a whole multiple; 0: the task's (peg_in_hole 0.0005), else
    # 0.002 [s]
    timestep: 0.0
    # joints commanded by command_topic, in command order; empty: the task's but its teach joints
    # (no task: every servoed joint that is not a teach joint)
    controlled_joints: []
    # std_msgs/Float64MultiArray velocity commands [rad/s] in controlled_joints order
    command_topic: /velocity_controller/commands
    # seed of the trials' randomness
    seed: 0
    # controlled joints' start positions; empty: the task's (else the robot's home pose) [rad]
    initial_position: []
    # passive, gravity-compensated joints moved by ~/guide torques (teach mode; in lockstep each
    # guide message steps one period)
    teach_joints: []
    # publish /clock (sim time) at every control period
    publish_clock: true
    # lockstep: wall time without a command after which the sim re-publishes its waiting state, or
    # steps in real time with the last command [s]
    lockstep_timeout: 0.2
    # geometry_msgs/PoseStamped poses of the scene's mocap bodies (header.frame_id: the body, e.g.
    # the teaching device's hand; quaternion w, x, y, z), each held from the next step on; empty: no
    # subscription
    mocap_topic: /lff/mocap
    # lockstep: an accepted mocap pose steps one period with the controlled joints' last command, as
    # a command does (a person clocks the sim); false: it only moves the body
    mocap_steps: true
    # compensate the robot's weight in its motors
    gravity_compensation: true
    # open MuJoCo's viewer (needs a display)
    viewer: false
