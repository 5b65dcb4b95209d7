# The parameter vector theta of one parameter-space trial ([GB12] Sect. 6): one vector runs a
# whole trial (in mini-golf: where the ball lies, how fast and in which direction it is struck).
# One message on /lff/trial_parameters in every parameter-space trial bag, and one per attempt
# in a player's bag of attempts.

std_msgs/Header header     # stamp: when the trial (or the attempt) started
uint32 trial_id            # the 1-based trial (or attempt) it belongs to
string task                # the parameterised task: golf_wavy | golf_arctan | golf_wavy_2d | golf_arctan_2d | abstract_4d
string[] names             # parameter names in order, e.g. ball_x, ball_y, speed, angle
float64[] values           # theta, in `names` order (ball_x, ball_y [m], speed [m/s], angle [rad]; abstract_4d: unitless)
string source              # who chose theta: a player's id, or the learner's model (e.g. "multidonut last")
uint32 proposals           # rejection-sampling proposals drawn for this theta (docs/math.md §6.3); 0 when not sampled
