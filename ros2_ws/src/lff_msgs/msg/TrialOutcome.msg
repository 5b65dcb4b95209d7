# The outcome of one robot trial, published on /lff/trial_outcome by the sim bridge (label_source
# "auto") and by the trial manager once the trial is labelled.

int8 GRADE_WORSE = -1
int8 GRADE_NO_CHANGE = 0
int8 GRADE_BETTER = 1

std_msgs/Header header               # stamp: when the trial ended (sim time under use_sim_time)
uint32 trial_id                      # 1-based trial number within a session; 0 outside a session
string task                          # task name: flipup | basket | nao_basket
string robot                         # robot model: wam | ur5 | baxter | nao
bool success                         # true when the task was accomplished
string label_source                  # who judged it: "auto" (the sim's task monitor) or "human"
float64 reward                       # task reward in [0, 1] ([GB12] Sect. 4.3); NaN when none
int8 grade                           # tutelage grade against the previous trial ([GB12] Sect. 8): -1 worse, 0 no change, +1 better
builtin_interfaces/Duration duration # trial length, from reset to outcome (sim time)
string bag_path                      # rosbag2 directory holding the trial; empty when not recorded
string note                          # free-form text: failure mode, monitor details, a person's remark
string failure_mode                  # task-specific failure kind (flipup: too_little | too_much; basket: over | under; nao_basket: short | long); empty on success or when unknown
