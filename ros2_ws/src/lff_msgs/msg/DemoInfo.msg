# Description and label of one demonstration; one message on /lff/demo_info in every
# demonstration bag. The learner's fit reads its label from here.

std_msgs/Header header     # stamp: when the label was written
string task                # task name: flipup | basket | nao_basket | golf_wavy | golf_arctan | golf_wavy_2d | golf_arctan_2d | abstract_4d
string robot               # robot model the joints belong to: wam | ur5 | baxter | nao | putter | none (abstract_4d has no robot)
string[] joints            # joints demonstrated, in the order the learner should use
bool labelled              # false when nobody has labelled the demonstration yet
bool success               # the label: true for a successful attempt, false for a failure
string failure_mode        # failure kind, the class label of Balanced Mean (flipup: too_little | too_much; basket: over | under; nao_basket: short | long); empty on success or when unknown
float64 reward             # task reward in [0, 1] when known; NaN when unknown
string demonstrator        # who demonstrated: a person's name or a scripted demonstrator's id
string kind                # how it was recorded: kinesthetic | skeleton | trial (a robot trial of a learning session) | attempts (a player's parameter-space attempts: one /lff/trial_parameters and one /lff/trial_outcome per attempt)
string note                # free-form text
