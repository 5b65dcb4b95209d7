# What the learner streamed during one trial, published on /learner/trial_summary (reliable,
# transient local) when the stream ends: by its end rule, or at ~/stop_trial.

std_msgs/Header header     # stamp: when the trial stopped
uint32 commands            # velocity commands published (one per joint state received)
float64 duration           # span of the states answered (s, their header stamps)
float64 mean_exploration   # mean exploration eps over the commands, in [0, 1]
float64 max_exploration    # largest exploration eps
float64 mean_iterations    # mean optimiser iterations per command
float64 peak_speed         # largest commanded speed (norm of the velocity, rad/s)
uint32 skipped_states      # joint states without every one of `joints` (no command sent)
string stop_reason         # why the stream ended: the end rule (speed near zero, 1.5 x the longest demonstration), left_region: ..., or ~/stop_trial
float64 peak_limit_fraction # largest |velocity_i| / velocity limit_i the policy asked for (commands above 1 were scaled down to the limits)
uint32 bounded_commands    # commands scaled down to the velocity limits
float64 max_excursion      # farthest a state answered was outside the demonstrated region (rad)
uint32 resent_commands     # commands sent again for a state published again (a lockstep sim that did not hear the first)
string fingerprint         # digest of every command computed, in order: two trials with the same one commanded the same velocities
uint32 dropped_states      # joint states of the trial's publisher that never reached the learner (gaps in its sequence numbers)
