"""The declared parameters of the learner and the trial manager (ROS-free).

``config/learner.yaml`` and ``config/trial_manager.yaml`` are generated from these tables and
a test keeps them equal. The in-process sessions take their defaults from the same tables, so
a session in process is the node's session.
"""
from __future__ import annotations

from typing import Any

from lff_common import interfaces, params
from lff_common.bags.sets import DEFAULT_SET
from lff_learner.dmm import EXPLORATION_NORMS
from lff_learner.envelope import MARGIN_FRACTION
from lff_learner.model import FLOOR_FROM, METHODS, POINT_WEIGHTS
from lff_learner.paramspace.models import MODEL_NAMES, PARAMETER_METHOD
from lff_learner.policy import FIRST_STEPS, MULTIWAY, OPTIMIZERS
from lff_learner.power import N_BEST, SIGMA_FLOOR
from lff_learner.session import LABEL_MODES

K_LIMIT = 20
"""The most Gaussian components BIC may try: EM's cost grows with K, and a fit must finish in
seconds between trials."""
RESTARTS_LIMIT = 20
"""The most K-means/EM restarts per K, for the same reason."""
SESSION_METHODS = (*METHODS, PARAMETER_METHOD)
"""What a session may run: a velocity policy of the learner node, or the parameter-space
MultiDonut ([GB12] Sect. 6-7), which the trial manager draws from itself."""


def _k_range(config: Any) -> None:
    if config.k_min > config.k_max:
        raise ValueError(f"parameters k_min and k_max must satisfy k_min <= k_max, got "
                         f"{config.k_min} and {config.k_max}")


LEARNER = params.ParameterTable(interfaces.LEARNER_NODE, [
    params.strings("joints", "joint names, the order of state and command vectors; empty: the "
                   "first demonstration bag's DemoInfo.joints"),
    params.string("method", "dmm", "velocity policy", choices=METHODS),
    params.string("state_topic", interfaces.JOINT_STATES,
                  "sensor_msgs/JointState input (sensor-data QoS)", allow_empty=False),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS,
                  "std_msgs/Float64MultiArray velocity output, `joints` order [rad/s]",
                  allow_empty=False),
    params.integer("k_min", 1, "smallest number of Gaussian components tried by BIC",
                   minimum=1, maximum=K_LIMIT),
    params.integer("k_max", 8, "largest number of Gaussian components tried by BIC",
                   minimum=1, maximum=K_LIMIT),
    params.integer("restarts", 5, "K-means/EM restarts per K", minimum=1,
                   maximum=RESTARTS_LIMIT),
    params.double("reg_covar", 0.0, "covariance floor of every component, a fraction of each "
                  "standardised dimension's variance; 0: the method's default (dmm and power 0.2, "
                  "mean and balanced 1e-6, lff_learner.model.DEFAULT_REG_COVAR)", minimum=0.0,
                  maximum=0.999),
    params.string("floor_from", "fixed", "the velocity floor: fixed (reg_covar) or, beyond the "
                  "papers, demonstrations (at least the variance between the demonstrations' "
                  "velocities in the same state)", choices=FLOOR_FROM),
    params.string("point_weights", "time", "what a trajectory's point weighs in fits and "
                  "updates: time (one point per time step, the papers) or, beyond the papers, "
                  "path (the length of its step: a slow attempt weighs no more than a fast one "
                  "over the same path)", choices=POINT_WEIGHTS),
    params.integer("seed", 0, "seed of fits, updates and the DMM's random first steps",
                   minimum=0),
    params.double("lambda_max", 3.0, "maximum donut width lambda*", unit="conditional "
                  "standard deviations", above=0.0),
    params.string("exploration_norm", "max_eig", "norm of the conditional variance behind the "
                  "exploration eps", choices=EXPLORATION_NORMS),
    params.string("optimizer", "bfgs", "DMM maximiser: bfgs (with Start Check and Multi-way "
                  "search, [MRM13]) or gradient (plain gradient ascent, [GB12])",
                  choices=OPTIMIZERS),
    params.string("first_step", "random", "first velocity of a trajectory: random (a draw "
                  "from the DMM itself, [GB12] Algorithm 1) or mean (the GMR mean, "
                  "[GB11])", choices=FIRST_STEPS),
    params.string("multiway", "first", "when Multi-way search runs", choices=MULTIWAY),
    params.double("alpha", 0.5, "Balanced Mean mixing ratio (weight of the first class, "
                  "classes sorted)", minimum=0.0, maximum=1.0),
    params.integer("power_best", N_BEST, "PoWER: the attempts (demonstrations and trials) "
                   "with the highest reward whose parameters are averaged ([GB12] Eq. 18, "
                   "the importance sampling of [KP08])", minimum=1),
    params.double("power_sigma_floor", SIGMA_FLOOR, "PoWER: the smallest exploration standard "
                  "deviation of each parameter (velocity mean, slope)", unit="standardised units",
                  above=0.0),
    params.double("rest_speed", 0.05, "samples slower than this at a demonstration's start "
                  "and end are rest, trimmed before fitting", unit="rad/s", minimum=0.0),
    params.double("smoothing", 0.0, "moving-average window applied to positions before "
                  "differencing", unit="s", minimum=0.0),
    params.strings("demo_bags", "demonstration bags fitted at start-up (unless a checkpoint "
                   "is resumed)"),
    params.flag("reward_weighted", False, "fit at start-up weighting each point by its "
                "demonstration's reward ([GB12] Sect. 4.3)"),
    params.string("robot", "", "robot whose model file gives the joints' position and velocity "
                  "limits (wam, ur5, baxter, nao); empty: the first demonstration's "
                  "DemoInfo.robot"),
    params.doubles("velocity_limits", "velocity limits of the joints, `joints` order, for a "
                   "robot without a model here; empty: the robot model's", unit="rad/s"),
    params.double("region_margin", MARGIN_FRACTION, "how far a state may leave the "
                  "demonstrated range of a joint before a trial ends (left_region) or a query "
                  "is refused, as a fraction of that range (at least 0.05 rad)", minimum=0.0),
    params.string("model_dir", "~/.ros/lff_learner/models", "checkpoint directory: every fit "
                  "and update is saved here; the newest is resumed at start-up; empty: no "
                  "checkpoints"),
    params.flag("stream", True, "publish one command per joint state while a trial is active"),
    params.double("min_speed", 0.05, "a trial's stream ends once the commanded speed stays "
                  "below this (after having been faster than twice this)", unit="rad/s",
                  above=0.0),
    params.double("settle_time", 0.2, "... for this long; the stream also ends 1.5 x the "
                  "longest demonstration after its first command ([GB11])", unit="s",
                  minimum=0.0),
    params.flag("auto_stop", True, "end a trial's stream by the min_speed / settle_time / "
                "1.5 x rule; false: stream until ~/stop_trial (an outside controller decides)"),
    params.integer("stream_priority", 0, "SCHED_FIFO priority of the stream's thread and "
                   "of the middleware's threads that receive its states, so a state is "
                   "answered ahead of every normal-priority thread on the machine "
                   "(needs CAP_SYS_NICE or an rtprio limit; refused: a warning and normal "
                   "priority); 0: normal priority", minimum=0, maximum=99),
], rules=[_k_range])
"""The learner node (``ros2 run lff_learner learner``)."""

TRIAL_MANAGER = params.ParameterTable(interfaces.TRIAL_MANAGER_NODE, [
    params.string("task", "flipup", "task of the sessions run from parameters (a registered "
                  "task name)", allow_empty=False),
    params.string("robot", "", "robot of the task, stored in trial bags; empty: the sim's "
                  "report"),
    params.strings("demo_bags", "demonstration bags (method multidonut: players' bags of "
                   "attempts); empty: the training set demo_set under <bags_dir>/<task>/ "
                   "(multidonut: the player's)"),
    params.string("bags_dir", "", "where the shipped demonstrations are; empty: $LFF_ROOT/bags"),
    params.string("demo_set", "", "training set of <bags_dir>/<task>/ used when demo_bags is "
                  f"empty (a demonstrator's directory); empty: {DEFAULT_SET}, or the task's "
                  "only set"),
    params.string("method", "dmm", "learner method: a velocity policy of the learner node "
                  f"({', '.join(METHODS)}) or {PARAMETER_METHOD} (parameter space, one theta per "
                  "trial, drawn here; the task must be a parameter-space task)",
                  choices=SESSION_METHODS),
    params.string("model", "last", f"method {PARAMETER_METHOD}: the MultiDonut model of [GB12] "
                  "Sect. 7", choices=MODEL_NAMES),
    params.string("player", "S", f"method {PARAMETER_METHOD} without demo_bags: the shipped "
                  "player whose attempts seed the model (<bags_dir>/<task>/player_<player>)",
                  allow_empty=False),
    params.double("control_rate", 500.0, f"method {PARAMETER_METHOD}: the sim's control rate, "
                  "the period of the task controller's commands (the sim bridge's rate)",
                  unit="Hz", above=0.0),
    params.integer("max_trials", 20, "trial budget of a session", minimum=1),
    params.flag("stop_at_success", True, "end a session at its first success and merge its "
                "failed trials ([GB12] Algorithm 1); false: run every trial of max_trials and "
                "merge every one, successes included (the protocol of [MRM13] Sect. VI)"),
    params.string("label_mode", "auto", "auto (the sim's task monitor) or human "
                  "(~/label_trial)", choices=LABEL_MODES),
    params.flag("reward_mode", False, "reward-weighted fit and updates ([GB12] Sect. 4.3)"),
    params.integer("seed", 0, "session seed: the learner's fit and the sim's trial resets",
                   minimum=0),
    params.string("session_dir", "", "directory of the trial bags; an existing session there "
                  "is resumed; empty: ~/.ros/lff_sessions/<task>_<method>_seed<seed>"),
    params.flag("autostart", False, "run one session from these parameters at start-up, then "
                "exit (0 success, 1 no success within the budget, 2 the session could not run, "
                "130 cancelled)"),
    params.string("learner", "/" + interfaces.LEARNER_NODE, "the learner node's name",
                  allow_empty=False),
    params.string("sim", "/" + interfaces.SIM_NODE, "the sim bridge node's name",
                  allow_empty=False),
    params.string("state_topic", interfaces.JOINT_STATES, "joint states recorded into the "
                  "trial bags", allow_empty=False),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS, "commands recorded and "
                  "watched", allow_empty=False),
    params.string("outcome_topic", interfaces.TRIAL_OUTCOME, "the sim's automatic "
                  "TrialOutcome", allow_empty=False),
    params.double("outcome_timeout", 30.0, "wall time to wait for the sim's outcome after the "
                  "stream", unit="s", above=0.0),
    params.double("node_timeout", 120.0, "wall time to wait for a learner or sim that went "
                  "away", unit="s", above=0.0),
])
"""The trial manager node (``ros2 run lff_learner trial_manager``)."""

PETS = params.ParameterTable("pets", [
    params.string("condition", "success_failure", "the reward's reference: PC-GMM + GMR of "
                  "both kinds of demonstrations, of the successful ones only, or none (the "
                  "hole's position) ([HDM20] Sect. IV)",
                  choices=("success_failure", "success_only", "no_demo")),
    params.strings("demo_bags", "the teaching-device demonstration bags (not needed for "
                   "no_demo)"),
    params.integer("seed", 1, "the session's seed (PC-GMM, ensemble, planner, exploration)",
                   minimum=0),
    params.integer("episodes", 10, "learning episodes ([HDM20]: 10)", minimum=1),
    params.integer("random_episodes", 1, "exploration episodes with random actions first",
                   minimum=0),
    params.integer("steps", 50, "plans per episode (10 s at 5 Hz)", minimum=1),
    params.double("control_rate", 5.0, "plans per second ([HDM20]: 5 Hz)", unit="Hz",
                  above=0.0),
    params.double("servo_rate", 100.0, "the sim's control rate: one joint-velocity command per "
                  "state", unit="Hz", above=0.0),
    params.double("action_bound", 20.0, "largest flange velocity per axis", unit="mm/s",
                  above=0.0),
    params.double("eps", 2.0, "x-y distance beyond which Eq. 15 penalises u_z", unit="mm",
                  above=0.0),
    params.integer("epochs", 50, "ensemble training passes per episode", minimum=1),
    params.integer("pcgmm_sweeps", 30, "Gibbs sweeps of the PC-GMM", minimum=1),
    params.double("force_limit", 150.0, "the protective stop: an episode ends when the tool "
                  "force estimated from the joint efforts exceeds this (a UR5's default safety "
                  "limit)", unit="N", above=0.0),
    params.string("reference", "tip", "what the reference and the reward follow: the tip's "
                  "position, or the device's pose (tip and peg top)", choices=("tip", "pose")),
    params.integer("candidates", 300, "CEM candidates I", minimum=2),
    params.integer("iterations", 5, "CEM iterations L", minimum=1),
    params.integer("elites", 100, "CEM elites J", minimum=1),
    params.integer("horizon", 3, "planning horizon H", minimum=1),
    params.string("sim_node", interfaces.SIM_NODE, "the sim bridge node's name",
                  allow_empty=False),
    params.string("state_topic", interfaces.JOINT_STATES, "joint states in", allow_empty=False),
    params.string("pose_topic", interfaces.TRACKED_POSE, "the tracked tip pose in",
                  allow_empty=False),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS, "joint velocities out",
                  allow_empty=False),
])
"""The PETS controller node (``ros2 run lff_learner pets``)."""

GRASP_POLICY = params.ParameterTable("grasp_policy", [
    params.string("policy", "", "the learnt policy file (lff_learner.irl.agent.SavedPolicy, "
                  "what the grasp_irl training or `make demo --method birlf` saves); required"),
    params.string("object", "cuboid", "the grasp task's object", choices=("cuboid", "mug")),
    params.integer("episodes", 5, "grasp episodes to run", minimum=1, maximum=1000),
    params.string("sim_node", interfaces.SIM_NODE, "the sim bridge node's name",
                  allow_empty=False),
    params.string("state_topic", interfaces.JOINT_STATES, "the sim's sensor_msgs/JointState",
                  allow_empty=False),
    params.string("command_topic", interfaces.VELOCITY_COMMANDS,
                  "std_msgs/Float64MultiArray joint velocities, the task's controlled joints",
                  allow_empty=False),
    params.string("outcome_topic", interfaces.TRIAL_OUTCOME, "the sim's lff_msgs/TrialOutcome",
                  allow_empty=False),
    params.double("rate", 100.0, "the sim's control rate (its `rate` parameter)", unit="Hz",
                  above=0.0),
    params.double("timeout", 10.0, "wall time for each wait (a state, a service)", unit="s",
                  above=0.0),
])
"""The grasp policy executor (``ros2 run lff_learner grasp_policy``)."""
